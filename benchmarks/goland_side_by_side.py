"""Goland flutter, side by side: SHARPy's own Goland test and zfold-mbs, interleaved in one run.

SHARPy is not part of this repository and is not built by this script: pass the
directory of an already built SHARPy checkout (``--sharpy-dir``) and the Python
of the environment it is installed in (``--sharpy-python``).  SHARPy's test
``tests/linear/goland_wing/test_goland_flutter.py`` is run as a subprocess,
``python -m pytest <that file>``; its wall time (process start to exit) and the
pytest duration of the test call (``--durations``) are recorded, and the run
must end with ``1 passed``.

zfold-mbs is timed on ``models/goland.toml`` in the Python running this
script, in the same repetition as each SHARPy run:

* ``cli``: the cold CLI, ``zfold flutter models/goland.toml --full-order``, as a
  subprocess (process start to exit, imports included);
* ``case``: in this process, the whole case as ``benchmarks/flutter.py`` defines
  it: card -> linearization with the balanced wake (r_w from the card) ->
  flutter study -> full-order check of the neutral point (the in-process cache
  of component modes cleared first; imports are warm after the first run).

Printed: each repetition, the median and the minimum of each timing, the
ratios SHARPy / ours (SHARPy pytest wall / our cold CLI wall, SHARPy test call
/ our in-process case), and the 1-min load average before and after.  Wall time
on a shared machine is noisy: run it on an idle-ish machine and read the load.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/goland_side_by_side.py \\
        --sharpy-dir /path/to/sharpy --sharpy-python /path/to/sharpy-venv/bin/python [--repeat 3]

The two cases do not compute the same thing (SHARPy: 16 x 32 panels over both
half-wings, 160 wake rows, nonlinear static trim, a Krylov ROM of the UVLM,
20 speeds on 160..180 m/s and a frequency response; ours: 16 x 16 panels on a
mirrored half-wing, 160 wake rows, balanced wake r_w = 8 then a full-order
neutral point, 51 speeds on 100..200 m/s); the numbers are the cost of each
code's own Goland case, not of one identical computation.
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CARD = HERE.parent / "models" / "goland.toml"
SHARPY_TEST = "tests/linear/goland_wing/test_goland_flutter.py"


def _fail(msg: str, code: int) -> None:
    print(f"goland_side_by_side: {msg}", file=sys.stderr)
    raise SystemExit(code)


def _sharpy_run(sharpy_dir: Path, python: str) -> tuple[float, float]:
    """One SHARPy Goland test run; returns (process wall [s], pytest test-call duration [s])."""
    cmd = [python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--durations=0", "--durations-min=0",
           SHARPY_TEST]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=sharpy_dir, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0 or not re.search(r"\b1 passed\b", p.stdout):
        tail = (p.stdout + p.stderr).strip().splitlines()[-1:] or ["no output"]
        _fail(f"SHARPy Goland test did not pass (exit {p.returncode}): {tail[0]}", 3)
    m = re.search(r"^\s*([0-9.]+)s call\s+\S*test_goland_flutter", p.stdout, re.M)
    if m is None:
        _fail("could not read the test-call duration from pytest --durations output", 3)
    return wall, float(m.group(1))


def _cli_run(zfold: str, card_path: Path) -> tuple[float, float]:
    """One cold ``zfold flutter goland.toml --full-order``; returns (process wall [s], U_f [m/s])."""
    t0 = time.perf_counter()
    p = subprocess.run([zfold, "flutter", str(card_path), "--full-order"], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    m = re.search(r"U_f = ([0-9.]+) m/s", p.stdout)
    if p.returncode != 0 or m is None:
        _fail(f"zfold flutter failed (exit {p.returncode}): {(p.stderr or p.stdout).strip()[-200:]}", 3)
    return wall, float(m.group(1))


def _case_run(card) -> tuple[float, float, float]:
    """Whole Goland case in-process; returns (wall [s], cpu [s], full-order U_f [m/s])."""
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.study import flutter_study, full_order_neutral
    from zfold_mbs.structure.basis import component_modes

    component_modes.cache_clear()
    t0, c0 = time.perf_counter(), time.process_time()
    cm = coupled_model(card, reduce=True)
    st = flutter_study(card, coupled=cm, full_order=False)
    U, _ = full_order_neutral(st)
    return time.perf_counter() - t0, time.process_time() - c0, U


def _stats(xs: list[float]) -> str:
    return f"median {statistics.median(xs):6.2f} s  min {min(xs):6.2f} s  (" + ", ".join(f"{x:.2f}" for x in xs) + ")"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sharpy-dir", required=True, type=Path, help="directory of a built SHARPy checkout")
    ap.add_argument("--sharpy-python", default=None,
                    help="Python of SHARPy's environment (default: DIR/../.venv/bin/python if it exists)")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repetitions (default 3)")
    ap.add_argument("--card", type=Path, default=CARD, help="our Goland card (default: models/goland.toml)")
    args = ap.parse_args()

    sdir = args.sharpy_dir.resolve()
    if not (sdir / SHARPY_TEST).is_file():
        _fail(f"--sharpy-dir {args.sharpy_dir}: no {SHARPY_TEST} there", 2)
    spy = args.sharpy_python or str(sdir.parent / ".venv" / "bin" / "python")
    if shutil.which(spy) is None:
        _fail(f"--sharpy-python {spy}: not an executable", 2)
    if args.repeat < 1:
        _fail(f"--repeat {args.repeat}: must be at least 1", 2)
    if not args.card.is_file():
        _fail(f"--card {args.card}: no such file", 2)
    zfold = shutil.which("zfold", path=str(Path(sys.executable).parent)) or shutil.which("zfold")
    if zfold is None:
        _fail("the zfold command is not installed next to this Python", 2)

    from zfold_mbs.card import load_card

    card = load_card(args.card)
    threads = {k: os.environ.get(k, "unset") for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; {threads}")
    s_wall, s_call, c_wall, k_wall, k_cpu = [], [], [], [], []
    for i in range(args.repeat):
        sw, sc = _sharpy_run(sdir, spy)
        cw, cu = _cli_run(zfold, args.card)
        kw, kc, ku = _case_run(card)
        s_wall.append(sw); s_call.append(sc); c_wall.append(cw); k_wall.append(kw); k_cpu.append(kc)
        print(f"rep {i + 1}: SHARPy pytest {sw:6.2f} s (test call {sc:6.2f} s, passed); "
              f"zfold CLI --full-order {cw:5.2f} s (U_f {cu:.4f} m/s); "
              f"in-process case {kw:5.2f} s wall {kc:5.2f} s cpu (U_f {ku:.4f} m/s); "
              f"load {os.getloadavg()[0]:.2f}")
    print(f"SHARPy  python -m pytest {SHARPY_TEST}:  {_stats(s_wall)}")
    print(f"SHARPy  test call (pytest --durations):           {_stats(s_call)}")
    print(f"ours    zfold flutter {args.card.name} --full-order:   {_stats(c_wall)}")
    print(f"ours    in-process whole case (wall):             {_stats(k_wall)}")
    med = statistics.median
    print(f"ratio SHARPy pytest / our cold CLI:       median {med(s_wall) / med(c_wall):5.1f}  "
          f"min/min {min(s_wall) / min(c_wall):5.1f}")
    print(f"ratio SHARPy test call / our in-process:  median {med(s_call) / med(k_wall):5.1f}  "
          f"min/min {min(s_call) / min(k_wall):5.1f}")
    print(f"load average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
