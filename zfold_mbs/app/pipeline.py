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

Concurrency. A stage names the stages whose results it reads (``needs``;
``None``: every earlier stage, the sequential default). With ``workers > 1``
the stages run side by side, each as soon as the stages it needs are done: in
``workers`` local processes, a fresh one per stage (its engines run their
points in order, ``zfold_mbs.studies.engine.run_serially_here``), or as tasks
on the dask cluster at ``scheduler``. The numbers do not depend on it (every
stage is the same deterministic function with one BLAS thread), the report
keeps the stage order, and each finished stage is cached and written at once.
"""
from __future__ import annotations

import functools
import hashlib
import inspect
import json
import os
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from zfold_mbs import __version__, io
from zfold_mbs.report import StageOutput

__all__ = ["StageOutput", "Stage", "StudyResult", "code_digest", "run_study"]

#: environment of a stage process: one BLAS / OpenMP thread (the stages run side by side)
ONE_BLAS_THREAD = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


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
    needs : tuple of str, optional
        Stages whose results ``previous`` must hold (the stage waits for them);
        ``None`` (default): every earlier stage.
    cost : float
        Expected run time [s], an ordering hint only: of the stages ready together, a
        concurrent run starts the costlier first (longest-first packing on the workers).
    """

    name: str
    title: str
    run: Callable[[Path, Path, dict[str, dict]], StageOutput]
    inputs: tuple[Path, ...] = ()
    needs: tuple[str, ...] | None = None
    cost: float = 0.0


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


def _needs(stage: Stage, order: list[str]) -> tuple[str, ...]:
    if stage.needs is None:
        return tuple(order[: order.index(stage.name)])
    unknown = [n for n in stage.needs if n not in order[: order.index(stage.name)]]
    if unknown:
        raise ValueError(f"stage {stage.name!r}: needs {unknown} that do not run before it")
    return tuple(stage.needs)


def _timed(run: Callable, card_path: Path, out_dir: Path, previous: dict) -> tuple[StageOutput, float]:
    """Run one stage (in this process or as a dask task); returns its output and wall time [s]."""
    t0 = time.perf_counter()
    out = run(card_path, out_dir, previous)
    return out, time.perf_counter() - t0


def run_study(card_path: Path, out_dir: Path, stages: list[Stage], title: str,
              use_cache: bool = True, progress: bool = True, workers: int = 1,
              scheduler: str | None = None) -> StudyResult:
    """Run `stages`, writing ``report.md`` and ``results.json`` in `out_dir`.

    ``workers=1`` and no ``scheduler``: in order, in this process. Otherwise concurrently on
    dask (module docstring, "Concurrency"); the results are the same.
    """
    card_path = Path(card_path)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cache = out_dir / ".cache"
    card_text = card_path.read_text()
    order = [st.name for st in stages]
    needs = {st.name: _needs(st, order) for st in stages}
    study = StudyResult()
    outputs: dict[str, StageOutput] = {}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(stages), unit="stage", desc=title, leave=True)

    def cached(stage: Stage) -> tuple[Path, StageOutput | None]:
        cfile = cache / f"{stage.name}-{_stage_key(stage, card_text)}.json"
        return cfile, (_read_cache(cfile) if use_cache else None)

    def finish(stage: Stage, cfile: Path, out: StageOutput, seconds: float, from_cache: bool) -> None:
        if not from_cache:
            io.write_json(cfile, {"results": out.results, "markdown": out.markdown,
                                  "figures": list(out.figures)})
        study.cached[stage.name] = from_cache
        study.timings_s[stage.name] = seconds
        outputs[stage.name] = out
        # write after every stage so an interrupted run still has a valid report
        _write_outputs(out_dir, title, card_path, stages, outputs, study)
        if bar is not None:
            bar.update(1)

    def previous(stage: Stage) -> dict:
        return {n: outputs[n].results for n in needs[stage.name]}

    if workers <= 1 and scheduler is None:
        for stage in stages:
            if bar is not None:
                bar.set_postfix_str(stage.name)
            t0 = time.perf_counter()
            cfile, out = cached(stage)
            hit = out is not None
            if not hit:
                out, _ = _timed(stage.run, card_path, out_dir, previous(stage))
            finish(stage, cfile, out, time.perf_counter() - t0, hit)
    else:
        _run_concurrently(stages, needs, cached, finish, previous, card_path, out_dir, workers, scheduler, bar)
    if bar is not None:
        bar.close()
    study.results = {st.name: outputs[st.name].results for st in stages}
    study.timings_s = {st.name: study.timings_s[st.name] for st in stages}
    study.cached = {st.name: study.cached[st.name] for st in stages}
    return study


def _stage_process_init() -> None:
    """Initializer of a stage process: its engines run their points in order (the stage is one
    task of the concurrent run, which gets its parallelism from the sibling stages)."""
    from zfold_mbs.studies.engine import run_serially_here

    run_serially_here()


def _run_concurrently(stages, needs, cached, finish, previous, card_path, out_dir, workers, scheduler, bar) -> None:
    """Run the stages side by side: in fresh local processes, or on the dask cluster at `scheduler`."""
    if scheduler is None:
        _run_in_processes(stages, needs, cached, finish, previous, card_path, out_dir, workers, bar)
    else:
        _run_on_dask(stages, needs, cached, finish, previous, card_path, out_dir, workers, scheduler, bar)


def _schedule(stages, needs, cached, finish, submit, wait_first, bar) -> None:
    """Submit every stage whose needs are done (of the ready ones the costlier first) and finish
    stages as they complete. ``submit(stage) -> future``; ``wait_first(futures) -> finished``."""
    done: set[str] = set()
    running: dict = {}  # future -> (stage, cache file)
    try:
        while len(done) < len(stages):
            busy = {st.name for st, _ in running.values()}
            ready = [st for st in stages if st.name not in done and st.name not in busy
                     and all(n in done for n in needs[st.name])]
            for stage in sorted(ready, key=lambda st: -float(st.cost)):
                cfile, out = cached(stage)
                if out is not None:
                    finish(stage, cfile, out, 0.0, True)
                    done.add(stage.name)
                    continue
                running[submit(stage)] = (stage, cfile)
            if not running:
                continue
            if bar is not None:
                bar.set_postfix_str(", ".join(st.name for st, _ in running.values()))
            for fut in wait_first(list(running)):
                stage, cfile = running.pop(fut)
                out, seconds = fut.result()  # a stage's exception is re-raised here
                finish(stage, cfile, out, seconds, False)
                done.add(stage.name)
    finally:
        for fut in running:
            fut.cancel()


def _run_in_processes(stages, needs, cached, finish, previous, card_path, out_dir, workers, bar) -> None:
    """The stages on `workers` local processes, one fresh process per stage.

    A stage process exits after its stage (``max_tasks_per_child=1``), so no stage inherits the
    memory of another: a long-lived worker that runs stage after stage grows without bound in
    native (non-Python) memory (measured on ``zfold reproduce``, 2 dask workers: 6.8 GiB in one
    worker, 0.8 GiB for the largest stage in a process of its own; benchmarks/reproduce_memory.py).
    """
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    saved = {k: os.environ.get(k) for k in ONE_BLAS_THREAD}
    os.environ.update(ONE_BLAS_THREAD)  # inherited by the stage processes at their start
    pool = ProcessPoolExecutor(max_workers=max(int(workers), 2), mp_context=multiprocessing.get_context("spawn"),
                               initializer=_stage_process_init, max_tasks_per_child=1)
    try:
        _schedule(stages, needs, cached, finish,
                  lambda stage: pool.submit(_timed, stage.run, card_path, out_dir, previous(stage)),
                  lambda futures: wait(futures, return_when=FIRST_COMPLETED)[0], bar)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _run_on_dask(stages, needs, cached, finish, previous, card_path, out_dir, workers, scheduler, bar) -> None:
    """The stages as tasks on the dask cluster at `scheduler`."""
    from distributed import wait

    from zfold_mbs.studies.engine import Engine

    with Engine(workers=max(int(workers), 2), scheduler=scheduler) as engine:
        client = engine.client
        _schedule(stages, needs, cached, finish,
                  lambda stage: client.submit(_timed, stage.run, card_path, out_dir, previous(stage),
                                              key=f"zfold-stage-{stage.name}-{uuid.uuid4().hex[:8]}", pure=False,
                                              retries=0, priority=float(stage.cost)),
                  lambda futures: wait(futures, return_when="FIRST_COMPLETED").done, bar)


def _write_outputs(out_dir: Path, title: str, card_path: Path, stages: list[Stage],
                   outputs: dict[str, StageOutput], study: StudyResult) -> None:
    """report.md and results.json of the stages finished so far, in stage order."""
    names = [st.name for st in stages if st.name in outputs]
    sections = [f"## {st.title}\n\n{outputs[st.name].markdown.strip()}\n" for st in stages if st.name in outputs]
    timing = "\n".join(
        f"| {name} | {study.timings_s[name]:.1f} | {'yes' if study.cached[name] else 'no'} |"
        for name in names
    )
    header = (f"# {title}\n\nModel card: `{card_path}` · zfold-mbs {__version__}\n\n"
              f"| stage | wall time [s] | from cache |\n|---|---|---|\n{timing}\n\n")
    io.write_text(out_dir / "report.md", header + "\n".join(sections))
    io.write_json(out_dir / "results.json", {"card": str(card_path), "version": __version__,
                                             "timings_s": {n: study.timings_s[n] for n in names},
                                             "stages": {n: outputs[n].results for n in names}})
