"""Per-step cost of the time-marching UVLM (aero.unsteady) on the baseline Z-fold grid.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/unsteady_step.py

Grid: 3 components x 8 spanwise x 6 chordwise panels (chord 0.18 m, component
length 0.75 m, Z-fold at 30 deg), mirrored, 24 wake rows at 0.30 c, U = 20 m/s.
Each step re-places the lattice on a vibrating surface (a small bending
shape), as the time-domain simulation does, except for ``rigid``.
Prints the mean wall time per step of every solver mode, and separately the
cost of rebuilding the lattice from station positions.
"""
from __future__ import annotations

import time


import numpy as np  # noqa: E402

from aero.lattice import Surface, build_lattice, flat_chart, lattice_from_stations, place_stations  # noqa: E402
from aero.unsteady import UnsteadySettings, UnsteadyUVLM  # noqa: E402

CHORD, LENGTH, SPEED = 0.18, 0.75, 20.0
FOLD = np.deg2rad(30.0)


def zfold_charts():
    spans = [np.array([0.0, LENGTH, 0.0]),
             LENGTH * np.array([0.0, np.cos(FOLD), np.sin(FOLD)]),
             np.array([0.0, LENGTH, 0.0])]
    roots, r = [], np.zeros(3)
    for s in spans:
        roots.append(r.copy())
        r = r + s
    return [flat_chart(r0, s, CHORD) for r0, s in zip(roots, spans)]


def vibrating(charts, amp):
    def moved(chart):
        return lambda u, v: chart(u, v) + np.stack([0 * u, 0 * u, amp * chart(u, v)[..., 1] ** 2], axis=-1)
    return [moved(c) for c in charts]


def main(n_steps: int = 200) -> None:
    charts = zfold_charts()
    lat0 = build_lattice([Surface(c, 6, 8) for c in charts], mirror=True)
    dt = 0.30 * CHORD / SPEED
    stations = lat0.stations()
    lattices = [lattice_from_stations([place_stations(st, ch) for st, ch in
                                       zip(stations, vibrating(charts, 1e-3 * np.sin(0.2 * i)))], mirror=True)
                for i in range(n_steps)]
    t0 = time.perf_counter()
    for i in range(n_steps):
        lattice_from_stations([place_stations(st, ch) for st, ch in
                               zip(stations, vibrating(charts, 1e-3 * np.sin(0.2 * i)))], mirror=True)
    rebuild = (time.perf_counter() - t0) / n_steps
    print(f"baseline grid: {lat0.n_panels} panels, {lat0.n_strips} strips, 24 wake rows, {n_steps} steps")
    print(f"{'mode':44s} {'ms/step':>8s}")
    print(f"{'lattice rebuild (caller side)':44s} {1e3 * rebuild:8.2f}")
    modes = {
        "rigid (cached LU + wake slots)": dict(rigid=True),
        "deforming, frozen wake (2 exact)": dict(wake_influence="frozen", exact_wake_rows=2),
        "deforming, exact wake": dict(wake_influence="exact"),
        "deforming, frozen (1 exact), reuse LU": dict(wake_influence="frozen", exact_wake_rows=1,
                                                     refactor_tolerance=0.05),
    }
    vel = np.zeros((lat0.n_panels, 3))
    for name, kw in modes.items():
        for kutta in ("lagged", "implicit"):
            st = UnsteadySettings(freestream=(SPEED, 0.0, 0.0), dt=dt, rho=1.225, wake_rows=24, kutta=kutta, **kw)
            sol = UnsteadyUVLM(st, lat0)
            t0 = time.perf_counter()
            for i in range(n_steps):
                sol.step(None if st.rigid else lattices[i], vel, vel)
            per = (time.perf_counter() - t0) / n_steps
            print(f"{name + ', ' + kutta:44s} {1e3 * per:8.2f}   ({sol.n_factorizations} LU)")


if __name__ == "__main__":
    main()
