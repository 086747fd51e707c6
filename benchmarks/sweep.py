"""Wall time of a card-key sweep in-process and on a dask local cluster (zfold_mbs.studies.sweep, .engine).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/sweep.py [--points N] [--workers N]
Sweeps the baseline card's fold angle over N points (one flutter study each),
first in-process, then on a local cluster of --workers processes (cluster
start-up timed separately), and checks that both give the same rows.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.studies.engine import Engine
from zfold_mbs.studies.sweep import Sweep, Vary, run_sweep

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=12)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    sweep = Sweep(load_card(CARD), [Vary.parse(f"configuration.fold_deg=0:55:{args.points}")])
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        serial = run_sweep(sweep, Path(d) / "serial")
        t_serial = time.perf_counter() - t
        t = time.perf_counter()
        with Engine(workers=args.workers) as eng:
            eng.client.wait_for_workers(args.workers)
            t_up = time.perf_counter() - t
            t = time.perf_counter()
            dist = run_sweep(sweep, Path(d) / "dask", engine=eng)
            t_dist = time.perf_counter() - t
    print(f"{CARD.name}: {sweep.size} flutter studies over configuration.fold_deg")
    print(f"in-process: {t_serial:.1f} s ({t_serial / sweep.size:.2f} s per point)")
    print(f"dask local cluster of {args.workers}: start {t_up:.1f} s, sweep {t_dist:.1f} s "
          f"(speed-up {t_serial / t_dist:.2f} x without start-up); rows identical: {serial.rows == dist.rows}")


if __name__ == "__main__":
    main()
