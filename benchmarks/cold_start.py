"""Cold start of the command line, as a ratio against another tree (e.g. a main commit).

Prints, per case, the median wall and CPU time (user + system of the child) of
fresh interpreters, the runs of this tree and of ``--against DIR`` alternating
(A B A B ...), so both see the same machine load:

* ``zfold --version``, ``zfold flutter --help``: the parser alone;
* ``zfold flutter goland`` (the whole study from a cold shell);
* the same study in a warm process: one interpreter runs it once to import and
  load everything, then again from the card (the in-process caches of component
  modes cleared); the second run is what a warm process pays.

Bytecode: with ``PYTHONDONTWRITEBYTECODE`` set and no ``__pycache__`` (an
editable install on such a machine), every start compiles the sources it
imports. ``--bytecode none`` measures that case (``PYTHONPYCACHEPREFIX`` pointed
at an empty folder per run); ``--bytecode cached`` (default) measures starts that
read compiled bytecode (written once before the runs).

    OMP_NUM_THREADS=1 python benchmarks/cold_start.py --against /path/to/main-checkout [--runs 5]

The other tree is imported through ``PYTHONPATH`` (its ``aero``, ``analyses`` and
``zfold_mbs`` shadow the installed ones), and run as ``python -m zfold_mbs.app.cli``.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

WARM = """
import contextlib, io, sys, time
from zfold_mbs.app.cli import main
from zfold_mbs.structure import basis
for k in range(2):
    for f in (basis.component_modes, getattr(basis, "_component_eigenvectors", None)):
        if hasattr(f, "cache_clear"):
            f.cache_clear()
    t0, c0 = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(io.StringIO()):
        main(["flutter", "goland"])
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
print(wall, cpu)
"""


def _env(tree: Path, prefix: str | None) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    if prefix is not None:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env["PYTHONPYCACHEPREFIX"] = prefix
    return env


def _run(argv: list[str], tree: Path, fresh_bytecode: bool) -> tuple[float, float, str]:
    """(wall, child cpu, stdout) of one fresh interpreter."""
    with tempfile.TemporaryDirectory() as prefix:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, *argv], env=_env(tree, prefix if fresh_bytecode else None),
                             capture_output=True, text=True, cwd=tree)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"{tree}: {' '.join(argv)} failed: {out.stderr.strip().splitlines()[-1:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, out.stdout


CASES = {
    "zfold --version": ["-m", "zfold_mbs.app.cli", "--version"],
    "zfold flutter --help": ["-m", "zfold_mbs.app.cli", "flutter", "--help"],
    "zfold flutter goland (cold)": ["-m", "zfold_mbs.app.cli", "flutter", "goland"],
}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--against", type=Path, required=True, help="the other tree (a checkout of a main commit)")
    ap.add_argument("--runs", type=int, default=5, help="alternating runs per tree and case (default 5)")
    ap.add_argument("--bytecode", choices=("cached", "none"), default="cached",
                    help="read compiled bytecode (default) or compile every source on every start")
    args = ap.parse_args()
    trees = {"this": HERE, "other": args.against.resolve()}
    fresh = args.bytecode == "none"
    if not fresh:  # write the bytecode once, so every measured start reads it
        for tree in trees.values():
            subprocess.run([sys.executable, "-m", "compileall", "-q", "aero", "analyses", "zfold_mbs"],
                           cwd=tree, check=True, env=dict(os.environ, PYTHONDONTWRITEBYTECODE=""))
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; bytecode {args.bytecode}; "
          f"this = {trees['this']}, other = {trees['other']}; medians of {args.runs} alternating runs")
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    for _ in range(args.runs):
        for name, argv in [*CASES.items(), ("flutter goland, warm process", ["-c", WARM])]:
            for who, tree in trees.items():
                wall, cpu, out = _run(argv, tree, fresh)
                if argv[0] == "-c":  # the warm run reports its own second-run times
                    wall, cpu = (float(x) for x in out.split()[-2:])
                times.setdefault((name, who), []).append((wall, cpu))
    for name in [*CASES, "flutter goland, warm process"]:
        med = {who: (statistics.median(w for w, _ in times[(name, who)]),
                     statistics.median(c for _, c in times[(name, who)])) for who in trees}
        print(f"{name:<32} this wall {med['this'][0]:6.3f} s cpu {med['this'][1]:6.3f} s | other wall "
              f"{med['other'][0]:6.3f} s cpu {med['other'][1]:6.3f} s | other/this wall "
              f"{med['other'][0] / med['this'][0]:5.2f}x cpu {med['other'][1] / med['this'][1]:5.2f}x")
    cold = statistics.median(w for w, _ in times[("zfold flutter goland (cold)", "this")])
    warm = statistics.median(w for w, _ in times[("flutter goland, warm process", "this")])
    print(f"this tree: cold - warm = {cold - warm:.3f} s wall")


if __name__ == "__main__":
    main()
