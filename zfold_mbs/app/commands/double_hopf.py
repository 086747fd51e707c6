"""`zfold double-hopf CARD --out DIR [--seed-offset E] [--seed-folds A:B:S] [--vectors-per-family N]`.

Double-Hopf localization of the card (paper Sec. V A, V C;
``zfold_mbs.bifurcation.study``): the low- and high-angle simultaneous-
neutrality curves over eps_A in [-0.35, -0.10] on a chain of local
common-coordinate charts (Eq. 35-38), the 1:2 resonant point on the
high-angle curve (Eq. 39) re-evaluated and polished in the direct coupled
descriptor (Table 4), the chart's error and Eq. (37) actions against the
direct descriptor, and the reachable unfolding (Eq. 45). Writes, atomically:

* ``DIR/double_hopf.json``  {point, curves, unfolding, chart, ...} (schema: docs/double-hopf.md)
* ``DIR/fig13_double_hopf.png``, ``DIR/fig15_unfolding.png``

Exit 2 for bad input (including a card without a switch on the seed slice),
3 when the computation fails (branches lost, Newton not converged).
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.io import write_json

NAME = "double-hopf"
HELP = "double-Hopf curves, 1:2 resonant point and unfolding of the Z-fold wing (paper Sec. V)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--seed-offset", type=float, default=-0.25, metavar="E",
                        help="offset slice whose controlling-branch switches seed the curves (default -0.25)")
    parser.add_argument("--seed-folds", default="0:30:5", metavar="A:B:S",
                        help="fold angles [deg] of the seed slice (default 0:30:5)")
    parser.add_argument("--vectors-per-family", type=int, default=None, metavar="N",
                        help="structural vectors per family (default: the card's); model-form check")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.app.commands.flutter_map import parse_range
    from zfold_mbs.bifurcation.pairs import DoubleHopfError
    from zfold_mbs.bifurcation.study import double_hopf_study, with_vectors_per_family

    if not math.isfinite(args.seed_offset):
        raise InputError(f"--seed-offset: must be finite, got {args.seed_offset}")
    a, b, s = parse_range(args.seed_folds, "--seed-folds")
    if not (s > 0 and b > a):
        raise InputError(f"--seed-folds: need START < STOP and STEP > 0, got {args.seed_folds!r}")
    n = int(math.floor((b - a) / s + 1e-9)) + 1
    folds = [round(a + i * s, 9) for i in range(n)]
    card = load_card(args.card)
    if args.vectors_per_family is not None:
        card = with_vectors_per_family(card, args.vectors_per_family)
    out = Path(args.out)
    t0 = time.perf_counter()
    try:
        study = double_hopf_study(card, seed_offset=args.seed_offset, seed_folds_deg=folds)
    except DoubleHopfError as exc:
        print(f"zfold double-hopf: computation failed: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 3
    write_json(out / "double_hopf.json", study.to_dict())
    figs = []
    if not args.no_figures:
        from zfold_mbs.bifurcation.figures import write_figures

        figs = write_figures(study, out)
    for c in (study.low, study.high):
        if c.points:
            X = c.x
            print(f"{c.name}-angle curve: {len(c.points)} points, offset {X[:, 0].min():+.3f} .. {X[:, 0].max():+.3f}, "
                  f"fold {math.degrees(X[:, 1].min()):.2f} .. {math.degrees(X[:, 1].max()):.2f} deg")
    p = study.point
    if p is None:
        print("no 1:2 point (Delta_12 = 0) on the high-angle curve inside the offset domain")
    else:
        print(f"1:2 point: offset {p.offset:+.4f}, fold {p.fold_deg:.3f} deg, V* {p.vstar:.4f} "
              f"(U* {p.speed:.3f} m/s), omega (L, H) = ({p.eigenvalues['L'].imag:.4f}, "
              f"{p.eigenvalues['H'].imag:.4f}) rad/s; paper (-0.2430, 12.65 deg, 1.943)")
        u = study.unfolding
        print(f"chart: max eigenvalue error {study.chart_check.max_relative:.2e} (relative), Eq. (37) actions vs "
              f"differences {study.actions_error:.2e}; unfolding scaled singular values "
              f"{', '.join(f'{x:.4g}' for x in u.scaled)} (condition {u.condition_scaled:.0f})")
    print(f"wrote {out / 'double_hopf.json'}" + (f" and {len(figs)} figures" if figs else "")
          + f" ({time.perf_counter() - t0:.1f} s)")
    return 0
