"""Timings of the aero core: influence matrices and the linear realization.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/uvlm_realization.py

Grids:
* baseline  - Z-fold Table 2: 3 components x 8 spanwise x 6 chordwise panels, chord 0.18 m,
              component length 0.75 m, mirrored, 24 wake rows at 0.30 c;
* reference - Eq. (24): 3 x 16 spanwise x 6 chordwise, 64 rows at 0.15 c;
* goland    - docs/references.md Sec. 4: 16 x 16 panels per side, mirrored, chord 1.8288 m,
              semispan 6.096 m, wake 10 chords at panel-length spacing (160 rows).
The target is the Goland linear realization <= 1.5 s (SHARPy's linear UVLM assembly ~14 s).
"""
from __future__ import annotations

import time

# this script is named like the package it times: drop its own folder from the path

import numpy as np  # noqa: E402

from aero.influence import bound_influence, wake_grids, wake_influence  # noqa: E402
from aero.lattice import Surface, build_lattice, flat_chart  # noqa: E402
from aero.linear import WakeSettings, build_linear  # noqa: E402


def straight_wing(n_components, length, chord, span_panels, chord_panels):
    surfaces = [Surface(flat_chart([0.0, k * length, 0.0], [0.0, length, 0.0], chord), chord_panels, span_panels)
                for k in range(n_components)]
    return build_lattice(surfaces, mirror=True)


GRIDS = {
    "baseline": dict(lattice=lambda: straight_wing(3, 0.75, 0.18, 8, 6), wake=WakeSettings.from_chords(24, 0.30, 0.18)),
    "reference": dict(lattice=lambda: straight_wing(3, 0.75, 0.18, 16, 6),
                      wake=WakeSettings.from_chords(64, 0.15, 0.18)),
    "goland": dict(lattice=lambda: straight_wing(1, 6.096, 1.8288, 16, 16),
                   wake=WakeSettings.from_chords(160, 1.0 / 16, 1.8288)),
}


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(repeat: int = 3) -> None:
    print(f"{'grid':10s} {'panels':>6s} {'wake st.':>8s} {'influence [s]':>14s} {'realization [s]':>16s}"
          f" {'FRF/omega [s]':>14s}")
    for name, g in GRIDS.items():
        lat = g["lattice"]()
        wake = g["wake"]

        def influence():
            bound_influence(lat)
            wake_influence(lat, wake_grids(lat, wake.n_rows + 1, wake.row_length))

        t_inf = best_of(influence, repeat)
        t_lin = best_of(lambda: build_linear(lat, wake, keep_operators=False), repeat)
        lin = build_linear(lat, wake, keep_operators=False)
        t_frf = best_of(lambda: lin.frequency_response(np.array([10.0]), 30.0), repeat)
        print(f"{name:10s} {lat.n_panels:6d} {lin.n_states:8d} {t_inf:14.3f} {t_lin:16.3f} {t_frf:14.3f}")
    print("realization = influence + LU elimination + all blocks (Eq. 72-75); best of", repeat)


if __name__ == "__main__":
    main()
