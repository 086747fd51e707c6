"""Real-time factor of the time-domain simulation (Exudyn + UVLM), baseline card.

Baseline card (models/zfold_baseline.toml): 3 components x 8 beam elements,
6 x 24 panels (6 chordwise x 8 spanwise per component), 24 transported wake
rows (+ the shed row), fixed fold from the card, U = 5 m/s, dt = dx_w / U,
small free response started along the first out-of-plane bending vector B1.
Prints the real-time factor (simulated / wall time) and the aerodynamic cost
per step for both geometry modes of the force element (zfold_mbs.coupling.force_element):
"linear" (reference influence, exact normals and velocities; the default for
fixed-fold runs) and "exact" (re-lattice and full wake influence every step;
the default for fold manoeuvres), plus a fold manoeuvre (0 -> 30 deg in 1 s, exact
geometry, prescribed hinges, 2 structural substeps per aerodynamic step), and
"structure": the same free response in still air (speed 0, the same dt), i.e. Exudyn's
generalized-alpha solver with the recorder but no aerodynamics: the ceiling of the
real-time factor of any coupled run at this step.
The machine is shared: beside the wall-clock real-time factor the CPU-time one
(simulated time / CPU time of this process) is printed, and the load average.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/simulate.py [--duration 4]
"""
from __future__ import annotations

import argparse
import os
import time


import numpy as np  # noqa: E402

from zfold_mbs.structure.basis import structural_model  # noqa: E402
from zfold_mbs.card import load_card  # noqa: E402
from zfold_mbs.simulation.manoeuvre import FoldSchedule, InitialState  # noqa: E402
from zfold_mbs.simulation.run import RunSettings, Simulation  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--card", default="models/zfold_baseline.toml")
    ap.add_argument("--speed", type=float, default=5.0)
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--modes", nargs="+", default=["structure", "linear", "exact", "fold"])
    ap.add_argument("--repeat", type=int, default=2, help="runs per mode; the lowest CPU time is reported (shared machine)")
    args = ap.parse_args()
    card = load_card(args.card)
    g = card.grid
    t0 = time.perf_counter()
    model = structural_model(card)
    print(f"card {card.model.name}: {card.n_components} x {g.beam_elements} elements, "
          f"{g.chord_panels} x {g.span_panels_per_component * card.n_components} panels, {g.wake_rows} wake rows "
          f"(+ shed row), U = {args.speed:g} m/s, fold {card.configuration.fold_deg:g} deg "
          f"(structural model {time.perf_counter() - t0:.2f} s)")
    qdot = np.zeros(model.n_q)
    qdot[model.index("B1")] = 0.02
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for mode in args.modes:
        runs = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            if mode == "fold":
                settings = RunSettings(speed=args.speed, duration=max(args.duration, 1.2),
                                       fold=FoldSchedule(0.0, np.radians(30.0), duration=1.0))
                sim = Simulation(card, settings)
            elif mode == "structure":
                dt = card.grid.wake_spacing * card.components[0].chord / args.speed
                settings = RunSettings(speed=0.0, dt=dt, duration=args.duration,
                                       initial=InitialState("mode", q=np.zeros(model.n_q), qdot=qdot))
                sim = Simulation(card, settings, model=model)
            else:
                settings = RunSettings(speed=args.speed, duration=args.duration, geometry=mode,
                                       initial=InitialState("mode", q=np.zeros(model.n_q), qdot=qdot))
                sim = Simulation(card, settings, model=model)
            build = time.perf_counter() - t0
            c0 = time.process_time()
            res = sim.run()
            runs.append((res.summary, time.process_time() - c0, build))
        s, cpu, build = min(runs, key=lambda r: r[1])
        per_step = 1e3 * s["wall_time_s"] / s["steps"]
        if mode == "structure":
            print(f"  structure (still air): dt = {1e3 * s['dt_aero_s']:.2f} ms, {s['steps']} steps, wall "
                  f"{s['wall_time_s']:.2f} s, cpu {cpu:.2f} s -> real-time factor {s['real_time_factor']:.2f} wall, "
                  f"{s['duration_s'] / cpu:.2f} cpu; per step {per_step:.2f} ms (Exudyn alone: the ceiling "
                  "of every coupled mode at this step)")
            continue
        print(f"  {mode:6s} ({s['geometry']}): dt = {1e3 * s['dt_aero_s']:.2f} ms x {s['substeps']} substeps, "
              f"{s['steps']} steps, wall {s['wall_time_s']:.2f} s, cpu {cpu:.2f} s (build {build:.2f} s) -> "
              f"real-time factor {s['real_time_factor']:.2f} wall, {s['duration_s'] / cpu:.2f} cpu; "
              f"per step {per_step:.2f} ms of which aero {s['aero_ms_per_step']:.2f} ms")


if __name__ == "__main__":
    main()
