"""`zfold aero CARD --alpha-deg A --speed U [--json]`: steady lift of the undeformed card geometry.

Rigid lattice of the card (fold and symmetry plane applied, grid from the
card, ``zfold_mbs.coupling.geometry``) at angle of attack A, steady horseshoe wake
along +x (``aero.steady``). Prints a short table, or with ``--json`` exactly
``{"CL", "CDi", "lift_N", "span_stations_m", "section_cl"}``. CL and CDi use
the projected planform area (both halves when mirrored); lift_N is the total
lift (both halves); stations and section cl are the real half, root to tip.
"""
from __future__ import annotations

import argparse
import json
import math

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError

NAME = "aero"
HELP = "steady lift of the undeformed card geometry at an angle of attack"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("card", help="model card (TOML)")
    parser.add_argument("--alpha-deg", type=float, required=True, help="angle of attack [deg]")
    parser.add_argument("--speed", type=float, required=True, help="freestream speed [m/s], > 0")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args: argparse.Namespace) -> int:
    from aero.steady import solve_steady
    from zfold_mbs.coupling.geometry import undeformed_lattice

    if not math.isfinite(args.alpha_deg) or abs(args.alpha_deg) >= 90.0:
        raise InputError(f"--alpha-deg: must be finite and within (-90, 90), got {args.alpha_deg}")
    if not math.isfinite(args.speed) or args.speed <= 0.0:
        raise InputError(f"--speed: must be > 0 m/s, got {args.speed}")
    card = load_card(args.card)
    lattice = undeformed_lattice(card)
    res = solve_steady(lattice, math.radians(args.alpha_deg), speed=args.speed, density=card.air.density)
    if args.json:
        print(json.dumps({
            "CL": res.CL,
            "CDi": res.CDi,
            "lift_N": res.lift_N,
            "span_stations_m": res.span_stations_m.tolist(),
            "section_cl": res.section_cl.tolist(),
        }))
        return 0
    conf = card.configuration
    print(f"{card.model.name}: alpha {args.alpha_deg:g} deg, U {args.speed:g} m/s, fold {conf.fold_deg:g} deg, "
          f"{lattice.n_panels} panels{' (mirrored)' if lattice.mirror else ''}, S_ref {res.reference_area:.4g} m^2")
    print(f"  CL {res.CL:.5f}   CDi {res.CDi:.6f}   lift {res.lift_N:.5g} N")
    print(f"  {'y [m]':>9s} {'cl':>9s}")
    for y, cl in zip(res.span_stations_m, res.section_cl):
        print(f"  {y:9.4f} {cl:9.5f}")
    return 0
