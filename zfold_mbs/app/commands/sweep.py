"""`zfold sweep CARD --vary KEY=START:STOP:N [--vary ...] --out DIR [--workers N | --scheduler ADDRESS]`.

Cartesian parameter sweep over any numeric card keys (dotted paths with a
0-based index for ``component`` and ``hinge``: ``configuration.fold_deg``,
``hinge.0.frequency_ratio``, ``component.1.gj``), one flutter study per point
(``zfold_mbs.studies.sweep``), on dask.distributed: a local cluster of
``--workers`` processes (default 2; 1 runs in-process) or an existing cluster
at ``--scheduler``. Every point card is validated before any work starts.
Writes, atomically:

* ``DIR/points/<key>.json``  one file per finished point (a rerun skips these)
* ``DIR/sweep.csv``          one row per point: inputs, U_f, V*, omega_f, f*, branch, residuals
* ``DIR/sweep.json``         {"card", "source", "vary", "columns", "points": [...]}

A point whose study fails internally is reported on stderr (one line each),
left out of ``points/`` so that a rerun retries it, and the exit code is 3.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from zfold_mbs.card import load_card

NAME = "sweep"
HELP = "Cartesian sweep of card keys, one flutter study per point, on dask.distributed"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML path or shipped name, see `zfold cards`)")
    parser.add_argument("--vary", action="append", required=True, metavar="KEY=START:STOP:N",
                        help="card key and N values from START to STOP (repeatable; the last varies fastest)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (rerun: finished points kept)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=2,
                       help="worker processes of a local dask cluster (default 2; 1: in-process)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="address of an existing dask scheduler, e.g. tcp://10.0.0.5:8786")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.studies.engine import Engine
    from zfold_mbs.studies.sweep import Sweep, Vary, run_sweep

    varies = [Vary.parse(v) for v in args.vary]  # syntax first: no card needed to report it
    card = load_card(args.card)
    sweep = Sweep(card, varies)  # every key and point card validated here, before any work
    engine = Engine(workers=args.workers, scheduler=args.scheduler)
    t0 = time.perf_counter()
    with engine:
        res = run_sweep(sweep, args.out, engine=engine, progress=not args.quiet)
    out = Path(args.out)
    print(f"{card.model.name}: {sweep.size} points ({res.computed} computed, {res.reused} from {out / 'points'}) "
          f"on {engine!r} in {time.perf_counter() - t0:.1f} s")
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.json'}")
    if res.failed:
        for r in res.failed:
            where = ", ".join(f"{k}={r[k]:g}" for k in res.keys)
            print(f"zfold sweep: error: point {where} failed: {r['error']}", file=sys.stderr)
        return 3
    return 0

