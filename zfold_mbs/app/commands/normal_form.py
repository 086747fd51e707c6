"""`zfold normal-form CARD [--beta B] [--point E DEG VSTAR] --out DIR`.

The local nonlinear study of the wing (``zfold_mbs.nonlinear.study``): the
1:2 double-Hopf point P0 (or the given point), the condensed Exudyn
restoring force and its check, the 26-state model and its 1:2 normal form
(Table 5 and the gauge invariants beside the paper's), the beta sweep of
Sec. VII, the offset point P_s with its quotient dynamics, and the
reconstruction errors of Table 6. Writes into DIR, atomically:

    normal_form.json   {"point", "beta", "rho_work", "omega0_rad_s", "eigenvalues_hat",
                        "coefficients", "invariants", "paper_table5", "paper_invariants",
                        "restoring_force_check", "beta_sweep", "reconstruction", "ps", ...}
    fig14.png, fig16.png, fig17.png, fig18.png, fig19.png

and prints a short summary. Bad input (card, beta, point): one line, exit 2.
A failed internal computation (Newton, condensation, integration): one line,
exit 3.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.io import write_json

NAME = "normal-form"
HELP = "1:2 double-Hopf normal form of the wing, quotient dynamics and reconstruction (Sec. V B-VI A)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--beta", type=float, default=0.25, metavar="B",
                        help="hinge cubic multiplier of Eq. (53a) (default 0.25)")
    parser.add_argument("--point", type=float, nargs=3, default=None, metavar=("E", "DEG", "VSTAR"),
                        help="scheduling point (offset, fold [deg], V*) instead of locating the 1:2 point")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")


def summary(doc: dict) -> str:
    p = doc["point"]
    c = doc["coefficients"]
    lines = [f"P0: offset {p['offset']:.5f}, fold {p['fold_deg']:.4f} deg, V* {p['vstar']:.5f}; "
             f"beta {doc['beta']:g}, rho_work {doc['rho_work']:.6g}"]
    for k in ("c", "d", "a_LL", "a_LH", "a_HL", "a_HH"):
        lines.append(f"  {k:5s} {c[k][0]: .5e} {c[k][1]: .5e}i   paper {doc['paper_table5'][k][0]: .5e} "
                     f"{doc['paper_table5'][k][1]: .5e}i")
    chk = doc["restoring_force_check"]
    lines.append(f"restoring force: observed order {chk['observed_order']:.2f}, rel. error at the working "
                 f"amplitude {chk['rel_errors'][chk['amplitudes'].index(1.0)]:.2e}")
    for r in doc["reconstruction"]:
        lines.append(f"  {r['point']:2s} {r['normal_form']:11s} {r['observation']:13s} e2 {r['e2_percent']:.5f} %  "
                     f"e_inf {r['einf_deg']:.4e} deg")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if not (math.isfinite(args.beta) and args.beta >= 0):
        raise InputError(f"--beta: must be a finite number >= 0, got {args.beta}")
    card = load_card(args.card)
    if card.model.omega0 is None:
        raise InputError("model.reference_frequency_hz: the normal form needs omega0 (Eq. 42)")
    from zfold_mbs.nonlinear.figures import write_figures
    from zfold_mbs.nonlinear.model import WingPoint
    from zfold_mbs.nonlinear.study import normal_form_study

    point = None if args.point is None else WingPoint(*args.point)
    try:
        study = normal_form_study(card, beta=args.beta, point=point,
                                  progress=lambda m: print(f"zfold normal-form: {m}", file=sys.stderr))
    except RuntimeError as exc:
        print(f"zfold normal-form: internal error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 3
    out = Path(args.out)
    doc = study.to_dict()
    doc["figures"] = [p.name for p in write_figures(study, out)]
    write_json(out / "normal_form.json", doc)
    print(summary(doc))
    return 0
