"""`zfold check CARD`: validate a model card (exit 0 and a one-line summary, or exit 2)."""
from __future__ import annotations

import argparse

from zfold_mbs.card import load_card

NAME = "check"
HELP = "validate a model card"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")


def run(args: argparse.Namespace) -> int:
    card = load_card(args.card)
    conf = card.configuration
    basis = ("structural basis auto (vectors per family chosen from the full-order frequencies)"
             if card.reduction.structural_basis == "auto" else f"{card.structural_order} elastic vectors")
    print(
        f"{args.card}: ok ({card.model.name}: {card.n_components} component(s), {len(card.hinges)} hinge(s), "
        f"offset {conf.offset:g}, fold {conf.fold_deg:g} deg, {basis} "
        f"+ {len(card.hinges)} hinge coordinates)"
    )
    return 0
