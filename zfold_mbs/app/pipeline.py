"""Staged, cached, interruptible study runs (used by `zfold reproduce`).

A study is a sequence of `Stage`s. Each stage is a pure function of the
model card (and the results of earlier stages) returning a JSON-able dict
and a Markdown fragment for the report. Results are cached under
``OUT/.cache/<stage>-<key>.json`` where the key hashes the card text, the
stage name, the package version, a digest of every source file of the
three packages (``aero``, ``analyses``, ``zfold_mbs``) and every other file
the stage declares it reads (``Stage.inputs``), so a rerun with the same
card, inputs and code is fast and any change recomputes.
Every file is written atomically: an interrupted run leaves complete files
from earlier stages and nothing half-written.
"""
from __future__ import annotations

import functools
import hashlib
import inspect
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from zfold_mbs import __version__, io

__all__ = ["StageOutput", "Stage", "StudyResult", "code_digest", "run_study"]


@dataclass(frozen=True)
class StageOutput:
    """What a stage produced: machine-readable results and a report fragment."""

    results: dict[str, Any]
    markdown: str
    figures: tuple[str, ...] = ()


@dataclass(frozen=True)
class Stage:
    """One step of a study.

    Parameters
    ----------
    name : str
        Key in ``results.json`` and cache file prefix.
    title : str
        Section heading in ``report.md``.
    run : callable
        ``run(card_path, out_dir, previous) -> StageOutput``; ``previous``
        maps earlier stage names to their ``results`` dicts.
    inputs : tuple of Path
        Files the stage reads besides the model card (e.g. a second card); their
        content is part of the cache key, so editing one recomputes the stage.
    """

    name: str
    title: str
    run: Callable[[Path, Path, dict[str, dict]], StageOutput]
    inputs: tuple[Path, ...] = ()


@dataclass
class StudyResult:
    """Outcome of a study run."""

    results: dict[str, dict] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    cached: dict[str, bool] = field(default_factory=dict)


@functools.lru_cache(maxsize=1)
def code_digest() -> str:
    """sha256 over the source of the packages aero, analyses and zfold_mbs (the code version)."""
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for pkg in ("aero", "analyses", "zfold_mbs"):
        for f in sorted((root / pkg).rglob("*.py")):
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def _stage_key(stage: Stage, card_text: str) -> str:
    try:
        src = inspect.getsource(stage.run)
    except (OSError, TypeError):
        src = stage.run.__qualname__
    h = hashlib.sha256()
    for part in (card_text, stage.name, __version__, code_digest(), src):
        h.update(part.encode())
        h.update(b"\0")
    for path in stage.inputs:
        path = Path(path)
        h.update(str(path.name).encode())
        h.update(path.read_bytes() if path.is_file() else b"<missing>")
        h.update(b"\0")
    return h.hexdigest()[:16]


def _read_cache(cfile: Path) -> StageOutput | None:
    """A cached stage output, or None when absent or unreadable (then the stage is recomputed)."""
    try:
        data = json.loads(cfile.read_text())
        return StageOutput(data["results"], data["markdown"], tuple(data.get("figures", ())))
    except (OSError, ValueError, KeyError, TypeError):
        return None


def run_study(card_path: Path, out_dir: Path, stages: list[Stage], title: str,
              use_cache: bool = True, progress: bool = True) -> StudyResult:
    """Run `stages` in order, writing ``report.md`` and ``results.json`` in `out_dir`."""
    card_path = Path(card_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cache = out_dir / ".cache"
    card_text = card_path.read_text()
    study = StudyResult()
    sections: list[str] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(stages), unit="stage", desc=title, leave=True)
    for stage in stages:
        if bar is not None:
            bar.set_postfix_str(stage.name)
        key = _stage_key(stage, card_text)
        cfile = cache / f"{stage.name}-{key}.json"
        t0 = time.perf_counter()
        out = _read_cache(cfile) if use_cache else None
        if out is not None:
            study.cached[stage.name] = True
        else:
            out = stage.run(card_path, out_dir, dict(study.results))
            io.write_json(cfile, {"results": out.results, "markdown": out.markdown,
                                  "figures": list(out.figures)})
            study.cached[stage.name] = False
        study.timings_s[stage.name] = time.perf_counter() - t0
        study.results[stage.name] = out.results
        sections.append(f"## {stage.title}\n\n{out.markdown.strip()}\n")
        # write after every stage so an interrupted run still has a valid report
        _write_outputs(out_dir, title, card_path, sections, study)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return study


def _write_outputs(out_dir: Path, title: str, card_path: Path, sections: list[str],
                   study: StudyResult) -> None:
    timing = "\n".join(
        f"| {name} | {study.timings_s[name]:.1f} | {'yes' if study.cached[name] else 'no'} |"
        for name in study.results
    )
    header = (f"# {title}\n\nModel card: `{card_path}` · zfold-mbs {__version__}\n\n"
              f"| stage | wall time [s] | from cache |\n|---|---|---|\n{timing}\n\n")
    io.write_text(out_dir / "report.md", header + "\n".join(sections))
    io.write_json(out_dir / "results.json", {"card": str(card_path), "version": __version__,
                                             "timings_s": study.timings_s,
                                             "stages": study.results})
