"""Run a folding simulation and read its histories as arrays.

The calibrated Z-fold wing folds from 0 to 60 deg in 0.5 s in a 3 m/s flow
(Exudyn generalized-alpha + UVLM, the hinges driven by the fold schedule);
the histories are numpy arrays keyed by name.

Run:  python examples/folding_simulation.py
"""
import numpy as np

from zfold_mbs import api as zf


def main() -> dict:
    run = zf.simulate_folding("zfold_baseline", speed=3.0, duration=0.6, fold_to_deg=60.0, fold_time=0.5)
    h = run.histories                                     # dict of (n_steps,) arrays, "t" first
    t, theta12, lift = h["t"], h["theta12_deg"], h["lift_N"]
    print(f"{len(t)} steps to t = {t[-1]:.3f} s; columns: {', '.join(h)}")
    print(f"hinge 12: {theta12[0]:.2f} -> {theta12[-1]:.2f} deg; lift {lift.min():.3f} .. {lift.max():.3f} N")
    i = np.searchsorted(t, 0.25)
    print(f"at t = {t[i]:.3f} s: theta12 = {theta12[i]:.2f} deg, tip deflection of component 3 "
          f"{1e3 * h['tip3_dz_m'][i]:.1f} mm")
    return {"result": run, "histories": h}


if __name__ == "__main__":
    main()
