"""`zfold branches CARD --out DIR [--offset E] [--folds DEG ...] [--map FILE] [--valley DEG]`.

Branch figures of one offset slice (paper Sec. IV B-C): root loci with
first-crossing insets (Fig. 9), V-g / V-f (Fig. 10), participation and energy
shares of the controlling roots (Fig. 11) and the L/H low-speed ancestor
shapes at the valley configuration (Fig. 12), plus ``branch_figures.json``
with the numbers behind every figure (see ``zfold_mbs.studies.branch_figures``).

Fold angles: ``--folds`` (default the paper's 6.25 12.5 13.125), or
``--map DIR/flutter_map.json`` to place them around the controlling-branch
switches that ``zfold flutter-map`` located on the ``--offset`` slice.
"""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError

NAME = "branches"
HELP = "root loci, V-g/V-f, shares and ancestor shapes around the switches of an offset slice (Figs. 9-12)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from zfold_mbs.studies.slice_defaults import DEFAULT_FOLDS_DEG, DEFAULT_OFFSET

    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--offset", type=float, default=DEFAULT_OFFSET, metavar="E",
                        help=f"structural-axis offset eps_A of the slice (default {DEFAULT_OFFSET})")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--folds", type=float, nargs="+", metavar="DEG",
                       help=f"fold angles [deg] (default {' '.join(f'{f:g}' for f in DEFAULT_FOLDS_DEG)})")
    group.add_argument("--map", metavar="FILE", help="flutter_map.json: fold angles around its switches on the slice")
    parser.add_argument("--valley", type=float, default=None, metavar="DEG",
                        help="fold angle of Fig. 12 (default: the first L-controlled one)")
    parser.add_argument("--speed-count", type=int, default=None, metavar="N",
                        help="sweep points over the card's speed range (default: the card's)")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.studies.branch_figures import DEFAULT_FOLDS_DEG, branch_figures, folds_around_switches

    if not math.isfinite(args.offset):
        raise InputError(f"--offset: must be finite, got {args.offset}")
    if args.speed_count is not None and args.speed_count < 2:
        raise InputError(f"--speed-count: must be >= 2, got {args.speed_count}")
    card = load_card(args.card)
    if card.model.omega0 is None:
        raise InputError("model.reference_frequency_hz: the branch figures use V* and f*; set f0")
    if args.map:
        path = Path(args.map)
        if not path.is_file():
            raise InputError(f"--map: file not found: {path}")
        try:
            switches = json.loads(path.read_text())["switches"]
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise InputError(f"--map: {path} is not a flutter_map.json with 'switches' ({exc})") from None
        folds = folds_around_switches(switches, args.offset)
    else:
        folds = tuple(args.folds) if args.folds else DEFAULT_FOLDS_DEG
    for f in folds:
        if not math.isfinite(f):
            raise InputError(f"--folds: must be finite, got {f}")
    res = branch_figures(card, args.out, offset=args.offset, folds_deg=folds, valley_fold_deg=args.valley,
                         speed_count=args.speed_count)
    for st in res.studies:
        c = st.card.configuration
        print(f"phi = {c.fold_deg:8.4f} deg: {st.controlling_label} controls, V_f* = {st.flutter_speed_vstar:.5f}, "
              f"f* = {st.flutter_frequency_ratio:.5f}")
    print(f"wrote {len(res.paths)} files to {args.out}")
    return 0
