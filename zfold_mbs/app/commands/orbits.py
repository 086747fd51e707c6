"""`zfold orbits CARD [--beta B] [--periods N] [--time-domain D] --out DIR`.

Periodic orbits of the wing's 1:2 normal form (``zfold_mbs.nonlinear.orbits``): the Eq. (51)
analogue point, Newton shooting of the high-frequency-dominant and the mixed phase-locked
orbit (Eq. 50, Table 7), Floquet multipliers (Eq. 52), the 26-state model started on each
orbit for N periods, the cubic-hinge sweep (Sec. VII, Eq. 53), and with ``--time-domain D``
the Exudyn + UVLM free response of D seconds at the same point against the normal form's
prediction (``zfold_mbs.nonlinear.time_domain``; about 1.2 s of wall time per simulated
second; without it ``time_domain_check`` is null). Writes into DIR, atomically:

    orbits.json   {"point", "omega0_rad_s", "lambda_hat", "coefficients", "orbits", "period_ratio",
                   "hinge_sweep", "time_domain_check", "paper_table7", ...}
    fig20.png, fig21.png, fig22.png (and fig_time_domain.png with --time-domain)

and prints a short summary. Bad input: one line, exit 2. A failed internal computation: one
line, exit 3.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.io import write_json

NAME = "orbits"
HELP = "periodic orbits of the 1:2 normal form, Floquet multipliers, cubic-hinge sweep (Sec. VI B, VII)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--beta", type=float, default=0.25, metavar="B",
                        help="hinge cubic multiplier of Eq. (53a) (default 0.25)")
    parser.add_argument("--periods", type=int, default=50, metavar="N",
                        help="periods of the 26-state check on each orbit (default 50)")
    parser.add_argument("--time-domain", type=float, default=0.0, metavar="D",
                        help="simulated seconds of the Exudyn + UVLM check (default 0: skipped)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")


def summary(doc: dict) -> str:
    p = doc["point"]
    lines = [f"point: offset {p['offset']:.6f}, fold {p['fold_deg']:.5f} deg, V* {p['vstar']:.6f}, "
             f"U {p['speed_m_s']:.4f} m/s; period ratio {doc['period_ratio']:.6f} (paper 1.99627)"]
    for o in doc["orbits"]:
        c26 = o["check_26_state"]
        lines.append(f"  {o['kind']:13s} T {o['period_s']:.9f} s  residual {o['shooting_residual']:.3e}  "
                     f"closure {o['closure']:.3e}  max|rho| {o['largest_nontrivial_modulus']:.6f}  "
                     f"peaks ({o['peak_amplitudes'][0]:.4g}, {o['peak_amplitudes'][1]:.4g})  "
                     f"26-state closure {c26['closure']:.3e}")
    td = doc.get("time_domain_check")
    if td:
        s = td["simulation"]["B3 tip twist"]
        lines.append(f"  Exudyn + UVLM {td['duration_s']:g} s: tip-twist growth {s['growth_rate_first_half_per_s']:.4f} 1/s, "
                     f"amplitude in the last {td['window_s']:g} s {s['amplitude_last_window_deg']:.4g} deg; "
                     f"undamped normal-form orbits: {len(td['normal_form_undamped']['orbits'])}")
    for r in doc["hinge_sweep"]:
        lines.append(f"  beta {r['beta']:5.3f}: max coefficient change {r['max_coefficient_change_ppm']:.4g} ppm, "
                     f"max dr_L {r['max_dr_L']:.3g}, max dr_H {r['max_dr_H']:.3g}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if not (math.isfinite(args.beta) and args.beta >= 0):
        raise InputError(f"--beta: must be a finite number >= 0, got {args.beta}")
    if args.periods < 1:
        raise InputError(f"--periods: must be >= 1, got {args.periods}")
    if not (math.isfinite(args.time_domain) and args.time_domain >= 0):
        raise InputError(f"--time-domain: must be a finite number >= 0, got {args.time_domain}")
    card = load_card(args.card)
    if card.model.omega0 is None:
        raise InputError("model.reference_frequency_hz: the normal form needs omega0 (Eq. 42)")
    from zfold_mbs.nonlinear.orbit_figures import write_figures
    from zfold_mbs.nonlinear.orbits import wing_orbits_study

    try:
        study = wing_orbits_study(card, beta=args.beta, n_periods=args.periods,
                                  progress=lambda m: print(f"zfold orbits: {m}", file=sys.stderr))
        doc = study.to_dict()
        doc["time_domain_check"] = None
        if args.time_domain > 0:
            from zfold_mbs.nonlinear.model import WingPoint
            from zfold_mbs.nonlinear.time_domain import time_domain_check

            print(f"zfold orbits: Exudyn + UVLM free response, {args.time_domain:g} s", file=sys.stderr)
            p = study.point_info
            doc["time_domain_check"] = time_domain_check(card, WingPoint(p["offset"], p["fold_deg"], p["vstar"]),
                                                         study.wnf, args.time_domain)
    except RuntimeError as exc:
        print(f"zfold orbits: internal error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 3
    out = Path(args.out)
    doc["figures"] = [p.name for p in write_figures(study, out)]
    if doc["time_domain_check"] is not None:
        from zfold_mbs.nonlinear.orbit_figures import time_domain_figure

        hist = doc["time_domain_check"].pop("_histories")
        doc["figures"].append(time_domain_figure(doc["time_domain_check"], hist, out).name)
    write_json(out / "orbits.json", doc)
    print(summary(doc))
    return 0
