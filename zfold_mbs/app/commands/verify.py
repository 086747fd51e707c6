"""`zfold verify CARD --out DIR [--quick]`: spatial and reduced-order verification (paper Sec. III).

Runs :func:`zfold_mbs.studies.verification.run_verification` (spatial
refinement at (-0.20, 0) against the common reference of Eq. 24; ROM
convergence at P1-P3 of Eq. 28 with the FRF error of Eq. 29) and writes
``verification.json``, ``verification.md`` (Table 3 beside the paper's) and
Figs. 3-7 into DIR (atomic writes). ``--quick`` runs the coarse subset of
``VerificationPlan.quick()`` (seconds instead of minutes).
"""
from __future__ import annotations

import argparse
import time

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError

NAME = "verify"
HELP = "spatial refinement and ROM convergence of the flutter point (paper Sec. III, Table 3, Figs. 3-7)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--quick", action="store_true", help="coarse subset for tests/CI")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from zfold_mbs.studies.verification import VerificationPlan, run_verification
    from zfold_mbs.studies.verification_report import write_verification

    card = load_card(args.card)
    if card.model.omega0 is None:
        raise InputError("model.reference_frequency_hz: verification reports V* and omega/omega0; set f0")
    plan = VerificationPlan.quick() if args.quick else VerificationPlan.paper()
    t0 = time.perf_counter()
    with tqdm(total=plan.n_models(), desc="verify", unit="model", disable=args.no_progress) as bar:
        def step(msg: str) -> None:
            bar.set_postfix_str(msg)
            bar.update()

        ver = run_verification(card, plan, progress=step)
    paths = write_verification(ver, args.out)
    print(f"wrote {len(paths)} files to {args.out} in {time.perf_counter() - t0:.1f} s "
          f"(V_f* ref {ver.reference.vstar:.5f}, omega_f/omega0 {ver.reference.frequency_ratio:.5f})")
    return 0
