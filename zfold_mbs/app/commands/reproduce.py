"""`zfold reproduce [--card CARD] --out DIR [--no-cache]`: every study of the paper, end to end.

Writes DIR/report.md (tables and figures, ours beside the paper's) and
DIR/results.json; a progress bar per stage; cached by card content and code
version, so a rerun is fast; interrupted runs leave no corrupt files.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from zfold_mbs.errors import InputError

NAME = "reproduce"
HELP = "run the paper's studies from the baseline card; writes report.md and results.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--card", default=None, help="model card (default: models/zfold_baseline.toml)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--no-cache", action="store_true", help="recompute every stage")
    parser.add_argument("--workers", type=int, default=2,
                        help="dask worker processes the independent stages run on (default 2; 1: in order, "
                             "in this process); the results do not depend on it")
    parser.add_argument("--scheduler", default=None, help="address of an existing dask scheduler (tcp://host:port)")


def run(args: argparse.Namespace) -> int:
    from zfold_mbs.card import load_card
    from zfold_mbs.app.pipeline import run_study
    from zfold_mbs.app.reproduce import default_card, stages

    card = Path(args.card) if args.card else default_card()
    if not card.is_file():
        raise InputError(f"--card: {card} is a directory, not a model card" if card.is_dir()
                         else f"--card: no such file {card}")
    load_card(card)  # validate before any work
    if args.workers < 1:
        raise InputError(f"--workers: must be an integer >= 1, got {args.workers}")
    t0 = time.perf_counter()
    study = run_study(card, Path(args.out), stages(), "zfold reproduce", use_cache=not args.no_cache,
                      workers=args.workers, scheduler=args.scheduler)
    print(f"wrote {Path(args.out) / 'report.md'} and results.json in {time.perf_counter() - t0:.1f} s "
          f"({sum(study.cached.values())} of {len(study.cached)} stages from cache)")
    return 0
