"""`zfold flutter-map CARD --out DIR [--offsets A:B:S] [--folds A:B:S] [--workers N | --scheduler ADDRESS] ...`.

Continued L/H neutral speeds and frequencies at every (eps_A, phi) of a grid,
the controlling branch, the envelope V_f* (Eq. 31) and the switches of the
controlling branch located by a bracketing search in fold angle
(``zfold_mbs.studies.flutter_map``; the branch-identity rule is in its
docstring and docs/flutter-map.md). Writes, atomically:

* ``DIR/flutter_map.json``  {"points": [...], "switches": [...]} (schema: docs/flutter-map.md)
* ``DIR/flutter_map.csv``   one row per point
* ``DIR/fig8.png``, ``DIR/figG1.png``, ``DIR/figG2.png``  slices in the manner of Figs. 8, G1, G2
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.io import write_json, write_text

NAME = "flutter-map"
HELP = "flutter map over structural-axis offset and fold angle with continued L/H branches"


def parse_range(text: str, option: str) -> tuple[float, float, float]:
    """'start:stop:step' (stop included) -> floats; a single number is a one-point range."""
    parts = text.split(":")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(f"{option}: expected START:STOP:STEP, got {text!r}") from None
    if len(vals) == 1:
        vals = [vals[0], vals[0], 1.0]
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise InputError(f"{option}: expected START:STOP:STEP, got {text!r}")
    return vals[0], vals[1], vals[2]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--offsets", default="-0.35:-0.10:0.05", metavar="A:B:S",
                        help="structural-axis offsets eps_A (default -0.35:-0.10:0.05)")
    parser.add_argument("--folds", default="0:60:5", metavar="A:B:S",
                        help="fold angles [deg] (default 0:60:5)")
    parser.add_argument("--workers", type=int, default=2,
                        help="dask worker processes of a local cluster for the grid (default 2; 1: in-process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on an existing dask cluster (tcp://host:port) instead of a local one")
    parser.add_argument("--branches", type=int, default=6, help="tracked structural branches per point (default 6)")
    parser.add_argument("--switch-tol", type=float, default=0.01, metavar="DEG",
                        help="bracket width of located switches [deg] (default 0.01)")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.studies.flutter_map import MapGrid, flutter_map

    if args.workers < 1:
        raise InputError(f"--workers: must be >= 1, got {args.workers}")
    if args.branches < 2:
        raise InputError(f"--branches: must be >= 2, got {args.branches}")
    if not (math.isfinite(args.switch_tol) and args.switch_tol > 0):
        raise InputError(f"--switch-tol: must be > 0, got {args.switch_tol}")
    grid = MapGrid.from_ranges(parse_range(args.offsets, "--offsets"), parse_range(args.folds, "--folds"))
    card = load_card(args.card)
    out = Path(args.out)
    t0 = time.perf_counter()
    fmap = flutter_map(card, grid, n_branches=args.branches, workers=args.workers, scheduler=args.scheduler,
                       switch_tol_deg=args.switch_tol, progress=not args.quiet)
    from zfold_mbs.flutter.resolution import map_resolution

    write_json(out / "flutter_map.json", {**fmap.to_dict(), "crossing_resolution": map_resolution(fmap, card)})
    write_text(out / "flutter_map.csv", fmap.to_csv())
    figs = []
    if not args.no_figures:
        from zfold_mbs.studies.map_figures import write_figures

        figs = write_figures(fmap, out, card.model.name)
    finite = sum(p.flutter_speed_vstar is not None for p in fmap.points)
    print(f"{card.model.name}: {finite}/{len(fmap.points)} points with a finite flutter speed, "
          f"{len(fmap.switches)} switches, {fmap.extra_evaluations} extra configurations, "
          f"{time.perf_counter() - t0:.1f} s")
    for s in fmap.switches:
        print(f"  switch at offset {s.offset:+.2f}, fold {s.fold_deg:.3f} deg: {s.from_} -> {s.to}")
    print(f"wrote {out / 'flutter_map.json'}, {out / 'flutter_map.csv'}"
          + (f" and {len(figs)} figures" if figs else ""))
    return 0
