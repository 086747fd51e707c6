"""Interrupted studies: SIGKILL at random moments, rerun, and the results equal a clean run.

After every kill each visible file (not a dot-file: the atomic writers of
``zfold_mbs.io`` write to a hidden temporary first) is complete: JSON parses
and equals the clean run's file of the same name, figures end with their
format's end marker. The stage cache key covers every file a stage reads
(``Stage.inputs``). Kill moments are drawn from a seeded generator between
0 and the clean run's wall time, so most land inside the computation and some
near the writes.
"""
import json
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from zfold_mbs.app.pipeline import Stage, StageOutput, run_study

ROOT = Path(__file__).resolve().parents[3]
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}

TOY = '''
import sys, time
from pathlib import Path
from zfold_mbs import io
from zfold_mbs.app.pipeline import Stage, StageOutput, run_study

def make(name):
    def run(card, out, previous):
        time.sleep(0.15)
        x = float(card.read_text().split("=")[1])
        values = [x * i for i in range(40000)]          # ~0.8 MB: a write that takes a while
        io.write_json(out / f"{name}.json", {"values": values})
        return StageOutput({"sum": sum(values), "previous": sorted(previous)}, f"{name}: {sum(values)}")
    return run

stages = [Stage(f"s{i}", f"Stage {i}", make(f"s{i}")) for i in range(5)]
run_study(Path(sys.argv[1]), Path(sys.argv[2]), stages, "toy", progress=False)
'''


def _visible(out: Path) -> list[Path]:
    return sorted(p for p in out.rglob("*") if p.is_file() and not any(part.startswith(".")
                                                                         for part in p.relative_to(out).parts))


def _complete(path: Path) -> bool:
    data = path.read_bytes()
    if path.suffix == ".png":
        return data.endswith(b"IEND\xaeB`\x82")
    if path.suffix == ".json":
        json.loads(data)
    return len(data) > 0


def _kill_at(argv, delay, cwd):
    proc = subprocess.Popen(argv, cwd=cwd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        proc.wait(timeout=delay)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)   # the whole group: worker processes included
        proc.wait()
    return proc.returncode


def _timed(argv, cwd):
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=cwd, env=ENV, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _sections(report: Path) -> list[str]:
    """report.md without its header (the header holds wall times and cache flags), durations
    in the text ("Wall time 25 s") masked."""
    return [re.sub(r"\d+(\.\d+)?\s?s\b", "<t> s", sec) for sec in report.read_text().split("\n## ")[1:]]


def _without_timings(obj):
    """A results document without its ``timings_s`` records (wall times differ between runs)."""
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items() if k != "timings_s"}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


def test_killed_staged_study_resumes_to_the_clean_result(tmp_path):
    script = tmp_path / "toy.py"
    script.write_text(TOY)
    card = tmp_path / "card.toml"
    card.write_text("x = 1.5")
    clean = tmp_path / "clean"
    wall = _timed([sys.executable, str(script), str(card), str(clean)], tmp_path)
    ref = json.loads((clean / "results.json").read_text())
    out = tmp_path / "out"
    rng = random.Random(16)
    for _ in range(4):
        _kill_at([sys.executable, str(script), str(card), str(out)], rng.uniform(0.3, wall), tmp_path)
        for p in _visible(out):
            assert _complete(p), p
            if p.suffix == ".json" and p.name != "results.json":
                assert p.read_bytes() == (clean / p.relative_to(out)).read_bytes()
        if (out / "results.json").exists():   # the stages written so far are a prefix of the clean run's
            done = json.loads((out / "results.json").read_text())["stages"]
            assert done == {k: ref["stages"][k] for k in list(ref["stages"])[:len(done)]}
    subprocess.run([sys.executable, str(script), str(card), str(out)], cwd=tmp_path, env=ENV, check=True)
    assert json.loads((out / "results.json").read_text())["stages"] == ref["stages"]
    assert _sections(out / "report.md") == _sections(clean / "report.md")
    assert [p.relative_to(out) for p in _visible(out)] == [p.relative_to(clean) for p in _visible(clean)]


def _read(card, out, previous):
    return StageOutput({"text": (card.parent / "other.toml").read_text()}, "")


def test_cache_key_covers_the_files_a_stage_reads(tmp_path):
    # a stage that reads a second card recomputes when that card changes (the reproduce stage of
    # the Goland wing reads models/goland.toml besides the study's card)
    card, other = tmp_path / "card.toml", tmp_path / "other.toml"
    card.write_text("x = 1")
    other.write_text("first")
    stage = Stage("read", "Read", _read, inputs=(other,))
    out = tmp_path / "out"
    assert run_study(card, out, [stage], "t", progress=False).results["read"]["text"] == "first"
    other.write_text("second")
    r = run_study(card, out, [stage], "t", progress=False)
    assert r.results["read"]["text"] == "second" and not r.cached["read"]
    assert run_study(card, out, [stage], "t", progress=False).cached["read"]


def test_reproduce_stages_declare_the_cards_they_read():
    from zfold_mbs.app.reproduce import GOLAND_CARD, stages

    by_name = {s.name: s for s in stages()}
    assert by_name["goland"].inputs == (GOLAND_CARD,) and GOLAND_CARD.is_file()


def _small_card(tmp_path) -> Path:
    """The baseline card on a coarse grid (4 elements and panels per component, 3 chordwise,
    12 wake rows of 0.6 c, 21 speeds): same physics, a few times cheaper."""
    text = (ROOT / "models" / "zfold_baseline.toml").read_text()
    for old, new in (("beam_elements = 8", "beam_elements = 4"), ("span_panels = 8", "span_panels = 4"),
                     ("chord_panels = 6", "chord_panels = 3"), ("wake_rows = 24", "wake_rows = 12"),
                     ("wake_spacing = 0.30", "wake_spacing = 0.60"), ("speed_count = 45", "speed_count = 21")):
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "small.toml"
    path.write_text(text)
    return path


def test_killed_flutter_map_leaves_no_partial_file_and_reruns_to_the_clean_map(tmp_path):
    card = _small_card(tmp_path)

    def argv(out):
        return [sys.executable, "-m", "zfold_mbs.app.cli", "flutter-map", str(card), "--offsets", "-0.25",
                "--folds", "10", "--workers", "1", "--quiet", "--out", str(out)]

    clean = tmp_path / "clean"
    wall = _timed(argv(clean), tmp_path)
    out = tmp_path / "out"
    rng = random.Random(7)
    for _ in range(2):
        _kill_at(argv(out), rng.uniform(0.5, wall), tmp_path)
        for p in _visible(out):
            assert _complete(p), p
            if p.suffix in (".json", ".csv"):
                assert p.read_bytes() == (clean / p.relative_to(out)).read_bytes()
    subprocess.run(argv(out), cwd=tmp_path, env=ENV, check=True, stdout=subprocess.DEVNULL)
    for name in ("flutter_map.json", "flutter_map.csv"):
        assert (out / name).read_bytes() == (clean / name).read_bytes()
    assert [p.name for p in _visible(out)] == [p.name for p in _visible(clean)]


@pytest.mark.slow
def test_killed_reproduce_resumes_to_the_clean_results(tmp_path):
    # the whole study (minutes on 2 cores from scratch); three kills at random moments; results
    # compared without their timings_s records and with durations in the report text masked
    def argv(out):
        return [sys.executable, "-m", "zfold_mbs.app.cli", "reproduce", "--out", str(out)]

    clean = tmp_path / "clean"
    wall = _timed(argv(clean), tmp_path)
    ref = json.loads((clean / "results.json").read_text())
    out = tmp_path / "out"
    rng = random.Random(3)
    for _ in range(3):
        _kill_at(argv(out), rng.uniform(1.0, wall), tmp_path)
        for p in _visible(out):
            assert _complete(p), p
    subprocess.run(argv(out), cwd=tmp_path, env=ENV, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    got = json.loads((out / "results.json").read_text())["stages"]
    assert _without_timings(got) == _without_timings(ref["stages"])
    assert _sections(out / "report.md") == _sections(clean / "report.md")
