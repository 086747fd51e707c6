"""Cross-check of the Exudyn + UVLM free response against the descriptor eigenvalue (docs/simulation.md).

Baseline card at fold 0 (its offset), linear model with two vectors per
family (``zfold_mbs.simulation.crosscheck.crosscheck_card``) and the full-order wake;
V_f from ``flutter_analysis`` over the card's speed range; free responses at
0.8 and 1.1 V_f started along the controlling eigenvector; matrix-pencil fit
of the tip signals after 1 s. Prints a Markdown table and writes the figure
docs/simulation-crosscheck.png.

The force element marches ``aero.unsteady``'s lagged scheme with the
quarter-row wake and ``"lumped"`` rate weighting over N_w rows, the discrete
counterpart of ``aero.linear`` for any row/panel ratio
(``zfold_mbs.plugin.force_element``).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/simulate_crosscheck.py
"""
from __future__ import annotations

import argparse
import time


import numpy as np  # noqa: E402

from zfold_mbs.card import load_card  # noqa: E402
from zfold_mbs.coupling.primitives import coupled_model  # noqa: E402
from zfold_mbs.simulation.crosscheck import crosscheck_card, flutter_reference, run_crosscheck  # noqa: E402
from zfold_mbs.io import save_figure  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--card", default="models/zfold_baseline.toml")
    ap.add_argument("--fold", type=float, default=0.0, help="fold [deg]")
    ap.add_argument("--duration", type=float, default=6.0)
    ap.add_argument("--figure", default="docs/simulation-crosscheck.png")
    ap.add_argument("--wake-refinement", type=int, default=1,
                    help="wake rows x r at row length / r for both models (default 1: the card's grid)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    card = crosscheck_card(load_card(args.card), fold_deg=args.fold, wake_refinement=args.wake_refinement)
    model = coupled_model(card, reduce=False)
    fl = flutter_reference(model)
    print(f"{card.model.name}, fold {args.fold:g} deg, offset {card.configuration.offset:g}, "
          f"wake "
          f"{card.grid.wake_rows} rows x {card.grid.wake_spacing:g} c: V_f = {fl.speed:.4f} m/s, "
          f"f_f = {fl.frequency / (2 * np.pi):.4f} Hz ({time.perf_counter() - t0:.1f} s)")
    fl, checks = run_crosscheck(card, durations=(args.duration, args.duration), flutter=fl, model=model)
    print()
    print("| U / V_f | U [m/s] | descriptor sigma [1/s] | simulated sigma [1/s] | growth error | "
          "descriptor f [Hz] | simulated f [Hz] | frequency error |")
    print("|---|---|---|---|---|---|---|---|")
    for c in checks:
        print(f"| {c.ratio:.2f} | {c.speed:.3f} | {c.reference.real:+.4f} | {c.fitted.real:+.4f} | "
              f"{100 * c.growth_error:+.1f} % | {c.reference.imag / (2 * np.pi):.4f} | "
              f"{c.fitted.imag / (2 * np.pi):.4f} | {100 * c.frequency_error:+.2f} % |")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(len(checks), 1, figsize=(7.5, 2.8 * len(checks)), sharex=True)
    for a, c in zip(np.atleast_1d(ax), checks):
        # the channel carrying the controlling component most strongly; its fitted component
        # Re(c exp(s (t - t0))) against the same start with the descriptor exponent
        fit, t = c.fit, c.histories["t"]
        j = int(np.argmin(np.abs(fit.exponents - c.fitted)))
        k = int(np.argmax(np.abs(fit.coefficients[j])))
        name = c.channels[k]
        coef = fit.coefficients[j, k]
        tm = t[t >= fit.t0]
        a.plot(t, c.histories[name], color="0.7", lw=0.8, label=f"simulated {name}")
        a.plot(tm, 2 * np.real(coef * np.exp(c.fitted * (tm - fit.t0))), lw=1.2,
               label=f"fitted component, s = {c.fitted.real:+.3f} {c.fitted.imag:+.3f}i")
        a.plot(tm, 2 * np.real(coef * np.exp(c.reference * (tm - fit.t0))), "k--", lw=1.0,
               label=f"descriptor eigenvalue {c.reference.real:+.3f} {c.reference.imag:+.3f}i")
        a.set_ylabel(name)
        a.set_title(f"U = {c.ratio:.1f} V_f = {c.speed:.2f} m/s", fontsize=9)
        a.legend(fontsize=7, loc="upper left")
        a.grid(alpha=0.3)
    np.atleast_1d(ax)[-1].set_xlabel("t [s]")
    fig.tight_layout()
    save_figure(fig, args.figure, dpi=110)
    print(f"\nwrote {args.figure} ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
