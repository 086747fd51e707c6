"""Study pipeline: cache hits reproduce results exactly; an interrupted stage keeps earlier files."""
import json

import pytest

from zfold_mbs.app.pipeline import Stage, StageOutput, run_study

CALLS = {"n": 0}


def _square(card, out, prev):
    CALLS["n"] += 1
    x = float(card.read_text().split("=")[1])
    return StageOutput({"x2": x * x}, f"x^2 = {x * x}")


def _boom(card, out, prev):
    raise KeyboardInterrupt


def test_cache_reuses_identical_results_and_recomputes_on_card_change(tmp_path):
    card = tmp_path / "c.toml"
    card.write_text("x = 3.0")
    out = tmp_path / "out"
    CALLS["n"] = 0
    r1 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    r2 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    assert CALLS["n"] == 1 and r2.cached["sq"]
    assert r1.results["sq"]["x2"] == r2.results["sq"]["x2"] == 9.0
    card.write_text("x = 4.0")
    r3 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    assert CALLS["n"] == 2 and r3.results["sq"]["x2"] == 16.0
    assert json.loads((out / "results.json").read_text())["stages"]["sq"]["x2"] == 16.0


def test_interrupted_stage_leaves_complete_earlier_outputs(tmp_path):
    card = tmp_path / "c.toml"
    card.write_text("x = 2.0")
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        run_study(card, out, [Stage("sq", "Square", _square), Stage("b", "Boom", _boom)], "t",
                  progress=False)
    data = json.loads((out / "results.json").read_text())
    assert data["stages"] == {"sq": {"x2": 4.0}}
    assert "x^2 = 4.0" in (out / "report.md").read_text()
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]


# ---------------------------------------------------------------- concurrent stages (dask)
def _rendezvous(card, out, prev):
    """Writes its own flag, then waits for its partner's: completes only if both run at once."""
    import time as _t
    from pathlib import Path as _P

    (out / "flags").mkdir(parents=True, exist_ok=True)
    _P(out / "flags" / f"{card.stem}-{_t.time_ns()}").write_text("here")
    t0 = _t.time()
    while len(list((out / "flags").glob("*"))) < 2:
        if _t.time() - t0 > 60:
            raise RuntimeError("partner stage never started: the stages did not run concurrently")
        _t.sleep(0.05)
    x = float(card.read_text().split("=")[1])
    return StageOutput({"x": x}, f"met, x = {x}")


def _double_of_sq(card, out, prev):
    return StageOutput({"y": 2.0 * prev["sq"]["x2"], "seen": sorted(prev)}, "double")


def _pickle_by_value():
    import sys

    import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])


def _meeting_stages():
    """Two stages that wait for each other, an independent one, and one that needs it."""
    return [Stage("meet1", "Meet 1", _rendezvous, needs=()),
            Stage("sq", "Square", _square, needs=()),
            Stage("meet2", "Meet 2", _rendezvous, needs=(), cost=5.0),
            Stage("dbl", "Double", _double_of_sq, needs=("sq",))]


def test_concurrent_stages_run_side_by_side_and_match_the_sequential_run(tmp_path):
    """Two independent stages meet (each waits for the other's flag file, so a sequential run
    could not finish them); a stage with ``needs`` sees exactly those results; results and
    report order equal the in-order run."""
    _pickle_by_value()
    card = tmp_path / "c.toml"
    card.write_text("x = 3.0")
    stages = _meeting_stages()
    conc = run_study(card, tmp_path / "conc", stages, "t", progress=False, workers=2)
    seq = run_study(card, tmp_path / "seq", [stages[1], Stage("dbl", "Double", _double_of_sq, needs=("sq",))],
                    "t", progress=False)
    assert conc.results["dbl"] == seq.results["dbl"] == {"y": 18.0, "seen": ["sq"]}
    assert conc.results["meet1"]["x"] == conc.results["meet2"]["x"] == 3.0
    assert list(conc.results) == ["meet1", "sq", "meet2", "dbl"]
    report = (tmp_path / "conc" / "report.md").read_text()
    assert report.index("## Meet 1") < report.index("## Square") < report.index("## Meet 2") < report.index("## Double")
    # the rerun is served from the cache, in order, without a cluster
    again = run_study(card, tmp_path / "conc", stages, "t", progress=False)
    assert all(again.cached.values()) and again.results == conc.results


def test_a_stage_cannot_need_a_later_stage(tmp_path):
    card = tmp_path / "c.toml"
    card.write_text("x = 1.0")
    with pytest.raises(ValueError, match="needs \\['sq'\\]"):
        run_study(card, tmp_path / "o", [Stage("dbl", "Double", _double_of_sq, needs=("sq",)),
                                         Stage("sq", "Square", _square)], "t", progress=False)


def _where(card, out, prev):
    import os

    from zfold_mbs.studies.engine import Engine

    return StageOutput({"pid": os.getpid(), "engine_distributed": Engine(workers=2).distributed}, "where")


def test_concurrent_stages_each_run_in_a_fresh_process_with_serial_engines(tmp_path):
    """Every stage of a concurrent local run gets a process of its own (none inherits another
    stage's memory), and the engines inside a stage run their points in that process."""
    import os

    card = tmp_path / "c.toml"
    card.write_text("x = 1.0")
    names = ["a", "b", "c", "d"]
    study = run_study(card, tmp_path / "out", [Stage(n, n, _where, needs=()) for n in names], "t",
                      progress=False, workers=2)
    pids = {study.results[n]["pid"] for n in names}
    assert len(pids) == 4 and os.getpid() not in pids
    assert [study.results[n]["engine_distributed"] for n in names] == [False] * 4


def test_concurrent_stages_on_a_dask_scheduler_match_the_sequential_run(tmp_path):
    """The same meeting stages as tasks on a dask cluster given by address (``--scheduler``)."""
    from distributed import LocalCluster

    _pickle_by_value()
    card = tmp_path / "c.toml"
    card.write_text("x = 3.0")
    stages = _meeting_stages()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        conc = run_study(card, tmp_path / "conc", stages, "t", progress=False, workers=2,
                         scheduler=cluster.scheduler_address)
    assert conc.results["dbl"] == {"y": 18.0, "seen": ["sq"]}
    assert conc.results["meet1"]["x"] == conc.results["meet2"]["x"] == 3.0
    assert list(conc.results) == ["meet1", "sq", "meet2", "dbl"]
