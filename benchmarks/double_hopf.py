"""Wall time of `zfold double-hopf` on the baseline card (paper Sec. V A, V C; target <= 60 s).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/double_hopf.py [--out DIR]
Prints the wall time of the whole command (seeds, curves on a chain of local
charts, the 1:2 point, chart check, unfolding, JSON and figures), the time of
each step, the number of charts and the point.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

# benchmarks/aero.py would shadow the aero package when this folder is first on sys.path
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != os.path.dirname(os.path.abspath(__file__))]

from zfold_mbs.app.cli import main as zfold  # noqa: E402

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output folder (default: a temporary one)")
    args = parser.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="double_hopf_"))
    t = time.perf_counter()
    c = time.process_time()
    rc = zfold(["double-hopf", str(CARD), "--out", str(out)])
    wall, cpu = time.perf_counter() - t, time.process_time() - c
    if rc != 0:
        raise SystemExit(f"zfold double-hopf exited with {rc}")
    doc = json.loads((out / "double_hopf.json").read_text())
    steps = ", ".join(f"{k} {v:.1f} s" for k, v in doc["timings_s"].items())
    print(f"zfold double-hopf {CARD.name}: wall {wall:.1f} s, cpu {cpu:.1f} s (target <= 60 s wall); {steps}")


if __name__ == "__main__":
    main()
