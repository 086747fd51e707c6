"""Cost of the Exudyn plugin on the two example user models (examples/plugin_*.py).

Prints, per model, the wall time of attaching the surfaces, of the coupled
linearization (Exudyn's ComputeLinearizedSystem, the finite-difference node
Jacobians, the linear UVLM), of the full-order flutter analysis, and the
time-domain cost per step (user's SolveDynamic with the plugin's pre-step
loads) and the real-time factor. The fastest of ``--repeat`` runs is reported
(shared machine); nothing here is asserted by the tests.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/plugin.py [--steps 200] [--repeat 3]
"""
from __future__ import annotations

import argparse
import importlib.util
import pathlib
import sys
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _example(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


def _best(fn, repeat):
    out, best = None, np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from zfold_mbs.plugin.flutter import flutter

    ts = _example("plugin_typical_section")
    bw = _example("plugin_beam_wingtip")
    cases = {
        "typical section AR 10": (lambda: ts.build(10, span_panels=10), ts.model, np.linspace(30.0, 55.0, 6),
                                  lambda U, lm, res, n: ts.free_response(10, U, n)),
        "beam + wingtip": (bw.build, bw.model, bw.SWEEP,
                           lambda U, lm, res, n: bw.simulate(U, lm.structure.Phi[:, 1], n_steps=n)),
    }
    for name, (build, model, sweep, run) in cases.items():
        w, t_build = _best(build, args.repeat)
        lm, t_lin = _best(lambda: model(w), args.repeat)
        res, t_fl = _best(lambda: flutter(lm, sweep), args.repeat)
        (t, _, el), t_run = _best(lambda: run(res.flutter_speed, lm, res, args.steps), 1)
        sim = t[-1] - t[0]
        print(f"{name}: n_q {lm.structure.n_q}, panels {lm.attached.lattice.n_panels}, wake states {lm.full.n_w}")
        print(f"  build + attach {t_build:.3f} s, linear model {t_lin:.3f} s, flutter {t_fl:.3f} s "
              f"(U_F {res.flutter_speed:.3f} m/s)")
        print(f"  time domain: {args.steps} steps in {t_run:.2f} s ({1e3 * t_run / args.steps:.1f} ms/step, "
              f"real-time factor {sim / t_run:.3f})")


if __name__ == "__main__":
    main()
