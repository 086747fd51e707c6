"""`zfold modes CARD [--fold DEG] [--offset E] [--count N] [--json]`.

Full-order natural frequencies of the Exudyn model and those of the reduced
structural basis (Eq. 23, 27) with the dominant coordinate of each reduced mode.
``--json`` prints {"full_order_hz": [...], "reduced_hz": [...], "reduced_labels": [...]}.
"""
from __future__ import annotations

import argparse
import math

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.io import to_json

NAME = "modes"
HELP = "natural frequencies: full-order Exudyn model and reduced structural basis"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--fold", type=float, default=None, metavar="DEG", help="fold angle phi [deg] (default: card)")
    parser.add_argument("--offset", type=float, default=None, metavar="E", help="structural-axis offset eps_A (default: card)")
    parser.add_argument("--count", type=int, default=10, metavar="N", help="number of frequencies listed (default 10)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args: argparse.Namespace) -> int:
    if args.count < 1:
        raise InputError(f"--count: must be >= 1, got {args.count}")
    for name in ("fold", "offset"):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            raise InputError(f"--{name}: must be finite, got {value}")
    card = load_card(args.card).with_configuration(offset=args.offset, fold_deg=args.fold)
    from zfold_mbs.structure.basis import structural_model  # Exudyn import only when needed

    model = structural_model(card)
    full = [float(f) for f in model.full.frequencies_hz[: args.count]]
    reduced = [float(f) for f in model.frequencies_hz[: args.count]]
    labels = list(model.mode_labels[: args.count])
    if args.json:
        print(to_json({"full_order_hz": full, "reduced_hz": reduced, "reduced_labels": labels}))
        return 0
    conf = card.configuration
    print(f"{card.model.name}: offset {conf.offset:g}, fold {conf.fold_deg:g} deg, "
          f"{card.grid.beam_elements} elements/component, q = ({', '.join(model.labels)})")
    print(f"{'mode':>4}  {'full [Hz]':>11}  {'reduced [Hz]':>12}  {'error':>8}  dominant")
    for i in range(max(len(full), len(reduced))):
        f = f"{full[i]:11.5f}" if i < len(full) else " " * 11
        if i < len(reduced):
            err = f"{100 * (reduced[i] / full[i] - 1):7.2f}%" if i < len(full) and full[i] > 0 else " " * 8
            print(f"{i + 1:4d}  {f}  {reduced[i]:12.5f}  {err:>8}  {labels[i]}")
        else:
            print(f"{i + 1:4d}  {f}")
    return 0
