"""Cost of the Exudyn plugin on the two example user models (examples/plugin_*.py).

Prints, per model, the wall time of attaching the surfaces, of the coupled
linearization (Exudyn's ComputeLinearizedSystem, the finite-difference node
Jacobians, the linear UVLM), of the full-order flutter analysis, and the
time-domain cost per step (user's SolveDynamic with the plugin's pre-step
loads) and the real-time factor. The fastest of ``--repeat`` runs is reported
(shared machine, the load average is printed before and after); nothing here is
asserted by the tests.

``--modes``: the cost of the modal basis on the beam + wingtip model, linear
model and flutter analysis with ``modes=6``, ``8`` and ``None`` (all modes of the
constrained system), and their flutter speeds.

``--spacing``: spanwise panel spacing against a converged reference. Flutter
speed of ``"tip"``, ``"uniform"`` and ``"cosine"`` spacing at increasing spanwise
panels, as the relative error against the finest ``"cosine"`` model (typical
section AR 10: 40 panels; beam + wingtip: 96 inboard + 32 wingtip panels), whose
``"tip"`` / ``"uniform"``-inboard-``"tip"``-wingtip counterparts are printed too
(the reference is spacing-independent to what they agree to).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/plugin.py [--steps 200] [--repeat 3]
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/plugin.py --modes [--repeat 3]
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/plugin.py --spacing
"""
from __future__ import annotations

import argparse
import importlib.util
import os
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


def _load() -> str:
    return "load average " + " ".join(f"{x:.2f}" for x in os.getloadavg()) + f" ({os.cpu_count()} cores)"


def modes_cost(repeat: int) -> None:
    """Linear model and flutter analysis of the beam + wingtip model with 6, 8 and all modes."""
    from zfold_mbs.plugin.flutter import flutter

    bw = _example("plugin_beam_wingtip")
    w = bw.build()
    rows = {}
    for modes in (6, 8, None):
        lm, t_lin = _best(lambda: bw.model(w, modes=modes), repeat)
        res, t_fl = _best(lambda: flutter(lm, bw.SWEEP), repeat)
        rows[modes] = t_lin + t_fl
        print(f"beam + wingtip, modes={modes}: n_q {lm.structure.n_q}, linear model {t_lin:.3f} s, "
              f"flutter {t_fl:.3f} s, total {t_lin + t_fl:.3f} s, U_F {res.flutter_speed:.4f} m/s, "
              f"omega_F {res.flutter_frequency:.4f} rad/s")
    print(f"  all modes / modes=8: {rows[None] / rows[8]:.2f} x, all modes / modes=6: {rows[None] / rows[6]:.2f} x")


def spacing_error() -> None:
    """Flutter-speed error of the spanwise spacings against a converged (finest cosine) reference."""
    from zfold_mbs.plugin.flutter import flutter

    ts = _example("plugin_typical_section")
    sweep = np.linspace(30.0, 55.0, 6)

    def typical(n, spacing):
        return flutter(ts.model(ts.build(10, span_panels=n, span_spacing=spacing)), sweep).flutter_speed

    ref = typical(40, "cosine")
    print(f"typical section AR 10 (8 chordwise panels), reference cosine 40 spanwise panels: U_F {ref:.5f} m/s "
          f"(tip 40: {100 * (typical(40, 'tip') / ref - 1):+.3f} %)")
    for n in (5, 10, 20):
        errs = {sp: 100 * (typical(n, sp) / ref - 1) for sp in ("tip", "uniform", "cosine")}
        print(f"  {n:2d} panels: " + ", ".join(f"{sp} {e:+.3f} %" for sp, e in errs.items()))

    bw = _example("plugin_beam_wingtip")

    def beam(n_in, n_tip, inboard, tip):
        w = bw.build(span_panels=n_in, tip_panels=n_tip, inboard_spacing=inboard, tip_spacing=tip)
        return flutter(bw.model(w), bw.SWEEP).flutter_speed

    ref = beam(96, 32, "cosine", "cosine")
    print(f"beam + wingtip (6 chordwise panels), reference cosine 96 + 32 spanwise panels: U_F {ref:.5f} m/s "
          f"(uniform + tip 96 + 32: {100 * (beam(96, 32, 'uniform', 'tip') / ref - 1):+.3f} %)")
    combos = (("uniform", "tip"), ("uniform", "uniform"), ("tip", "tip"), ("cosine", "cosine"))
    for n_in, n_tip in ((6, 2), (12, 4), (24, 8)):
        errs = {f"{a}+{b}": 100 * (beam(n_in, n_tip, a, b) / ref - 1) for a, b in combos}
        print(f"  {n_in:2d} + {n_tip:2d} panels (inboard+wingtip spacing): "
              + ", ".join(f"{k} {e:+.3f} %" for k, e in errs.items()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--modes", action="store_true", help="cost of modes=None against modes=6 and 8")
    ap.add_argument("--spacing", action="store_true", help="flutter-speed error of the span spacings")
    args = ap.parse_args()
    print(_load())
    if args.modes or args.spacing:
        if args.modes:
            modes_cost(args.repeat)
        if args.spacing:
            spacing_error()
        print(_load())
        return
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
    print(_load())


if __name__ == "__main__":
    main()
