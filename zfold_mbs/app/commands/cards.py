"""`zfold cards [--json]`: the model cards shipped with the package.

Any command that takes a CARD accepts a shipped card by name
(``zfold flutter goland``); ``zfold_mbs.cards`` finds them through
importlib.resources, so this works from any directory after ``pip install .``.
"""
from __future__ import annotations

import argparse

from zfold_mbs.io import to_json

NAME = "cards"
HELP = "list the model cards shipped with the package (usable by name as CARD)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print [{name, path, description}] as JSON")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.cards import describe, shipped_cards

    rows = [{"name": n, "path": str(p), "description": describe(p)} for n, p in shipped_cards().items()]
    if args.json:
        print(to_json(rows, indent=2))
        return 0
    width = max((len(r["name"]) for r in rows), default=4)
    for r in rows:
        print(f"{r['name']:<{width}}  {r['description']}")
        print(f"{'':<{width}}  {r['path']}")
    return 0
