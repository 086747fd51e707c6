"""Timings of the balanced wake reduction (Eq. 26): gramians and square-root balancing.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/reduction.py [--dense]

Wakes (same grids as benchmarks/uvlm_realization.py):
* baseline  - Z-fold Table 2 at fold 30 deg: 3 x 8 spanwise x 6 chordwise panels, mirrored,
              24 rows at 0.30 c   -> 576 wake states, 144 panels;
* reference - Eq. (24) at fold 0: 3 x 16 spanwise x 6 chordwise, 64 rows at 0.15 c
              -> 3072 states, 288 panels;
* goland    - 16 x 16 panels per side, mirrored, 160 rows at c/16 -> 2560 states, 256 panels.
Gramians by the structured low-rank ADI (aero.gramians, tol 1e-10, rank_tol 1e-8);
``--dense`` also times the dense Bartels-Stewart path on wakes up to 1200 states
(about 7 s per gramian at n = 1200 on one core, growing faster than n^3).
"""
from __future__ import annotations

import argparse
import time


import numpy as np  # noqa: E402

from aero.gramians import SparsePlusLowRank, gramian_factor  # noqa: E402
from aero.lattice import Surface, build_lattice, flat_chart  # noqa: E402
from aero.linear import WakeSettings, build_linear  # noqa: E402
from aero.reduction import balance_factors, frequency_grid, frf_error, project_wake, transfer  # noqa: E402


def zfold(span_panels: int, fold_deg: float):
    """Z-fold surfaces: component k+1 turned about x at the joint by +phi, then -phi (Z shape)."""
    phi = np.deg2rad(fold_deg)
    surfaces, root, angle = [], np.zeros(3), 0.0
    for k, sign in enumerate((0, 1, -1)):
        angle += sign * phi
        span = 0.75 * np.array([0.0, np.cos(angle), np.sin(angle)])
        surfaces.append(Surface(flat_chart(root.copy(), span, 0.18), 6, span_panels, name=f"c{k + 1}"))
        root = root + span
    return build_lattice(surfaces, mirror=True)


GRIDS = {
    "baseline": (lambda: zfold(8, 30.0), WakeSettings.from_chords(24, 0.30, 0.18), 0.09),
    "reference": (lambda: zfold(16, 0.0), WakeSettings.from_chords(64, 0.15, 0.18), 0.09),
    "goland": (lambda: build_lattice([Surface(flat_chart([0, 0, 0], [0, 6.096, 0], 1.8288), 16, 16)], mirror=True),
               WakeSettings.from_chords(160, 1.0 / 16, 1.8288), 0.9144),
}


DENSE_LIMIT = 1200  # states; the dense path costs minutes on the 2560/3072-state wakes


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dense", action="store_true", help="also time the dense Lyapunov path")
    args = parser.parse_args()
    print(f"{'grid':10s} {'states':>6s} {'panels':>6s} {'P [s]':>7s} {'rank/it':>9s} {'Q [s]':>7s}"
          f" {'rank/it':>9s} {'balance [s]':>11s} {'total [s]':>9s} {'e_G r=4,8 [%]':>14s}")
    for name, (make_lattice, wake, semichord) in GRIDS.items():
        lin = build_linear(make_lattice(), wake, keep_operators=False)
        a1 = SparsePlusLowRank(*lin.wake_generator_factors())
        zc, t_p = timed(lambda: gramian_factor(a1, lin.B1, method="adi"))
        zo, t_q = timed(lambda: gramian_factor(a1.transpose(), lin.C1.T, method="adi"))
        bt, t_b = timed(lambda: balance_factors(a1, lin.B1, lin.C1, zc, zo, 8))
        grid = frequency_grid(semichord, 10.0, count=30)
        g = transfer(a1, lin.B1, lin.C1, lin.D1, lin.Ddot1, 10.0, grid.omega)
        errs = []
        for r in (4, 8):
            ar, br, cr = project_wake(a1, lin.B1, lin.C1, bt.V[:, :r], bt.W[:, :r])
            errs.append(frf_error(g, transfer(ar, br, cr, lin.D1, lin.Ddot1, 10.0, grid.omega), grid.weights))
        print(f"{name:10s} {lin.n_states:6d} {lin.n_panels:6d} {t_p:7.2f} {zc.rank:5d}/{zc.iterations:<3d} {t_q:7.2f}"
              f" {zo.rank:5d}/{zo.iterations:<3d} {t_b:11.2f} {t_p + t_q + t_b:9.2f} {errs[0]:6.3f},{errs[1]:6.3f}")
        if args.dense and lin.n_states > DENSE_LIMIT:
            print(f"{'':10s} dense gramians: skipped above {DENSE_LIMIT} states")
        elif args.dense:
            _, t_d = timed(lambda: (gramian_factor(a1, lin.B1, method="dense"),
                                    gramian_factor(a1.transpose(), lin.C1.T, method="dense")))
            print(f"{'':10s} dense gramians: {t_d:.2f} s")
    print("P, Q = controllability / observability factor (rank / ADI steps); balance = SVD of Zo^T Zc"
          " + projection (Eq. 35); e_G = Eq. (29) over k = 0.01..2 (30 points), panel ports")


if __name__ == "__main__":
    main()
