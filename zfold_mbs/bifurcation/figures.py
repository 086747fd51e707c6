"""Figures of the double-Hopf study in the manner of the paper's Figs. 13 and 15 (Sec. V A, V C).

* ``fig13_double_hopf.png``: (a) the low- and high-angle simultaneous-neutrality
  curves in (eps_A, phi) with the 1:2 point (ours and the paper's) and the
  seeds (switches of the controlling branch); (b) the two normalized
  frequencies omega_L / omega_0, omega_H / omega_0 along each curve (and
  omega_H / 2); (c) the 1:2 detuning Delta_12 along each curve.
* ``fig15_unfolding.png``: (a) raw and box-scaled singular values of the
  unfolding Jacobian (Eq. 45), ours beside the paper's; (b) the local parameter
  samples (chart stencil) and the resonant point.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from zfold_mbs.bifurcation.study import PAPER, DoubleHopfStudy
from zfold_mbs.figures import subplots
from zfold_mbs.io import save_figure

__all__ = ["plot_fig13", "plot_fig15", "write_figures"]

STYLE = {"low": dict(color="tab:blue", ls="-"), "high": dict(color="tab:red", ls="-")}


def _curve_arrays(curve):
    X = curve.x if curve.points else np.zeros((0, 3))
    fL = np.array([p.frequency_ratio["L"] for p in curve.points])
    fH = np.array([p.frequency_ratio["H"] for p in curve.points])
    det = np.array([p.detuning for p in curve.points])
    return X, fL, fH, det


def plot_fig13(study: DoubleHopfStudy):
    """Fig. 13 (a) curves, (b) frequency branches, (c) detuning."""
    fig, (a, b, c) = subplots(1, 3, figsize=(13.5, 4.2))
    for curve in (study.low, study.high):
        if not curve.points:
            continue
        X, fL, fH, det = _curve_arrays(curve)
        st = STYLE[curve.name]
        a.plot(X[:, 0], np.degrees(X[:, 1]), lw=1.6, label=f"{curve.name}-angle curve", **st)
        b.plot(X[:, 0], fL, lw=1.4, label=rf"$\omega_L/\omega_0$ ({curve.name})", color=st["color"], ls="-")
        b.plot(X[:, 0], fH / 2, lw=1.0, label=rf"$\omega_H/(2\omega_0)$ ({curve.name})", color=st["color"], ls="--")
        c.plot(X[:, 0], det, lw=1.4, label=curve.name, **st)
    for s in study.seeds:
        a.plot(s.offset, math.degrees(s.fold), "kx", ms=6)
    a.plot([], [], "kx", label="slice seeds (V_L = V_H, interpolated)")
    p = study.point
    if p is not None:
        for ax, y in ((a, p.fold_deg), (b, p.frequency_ratio("L")), (c, 0.0)):
            ax.plot(p.offset, y, "k*", ms=12, label="1:2 point (ours)" if ax is a else None)
    a.plot(PAPER["offset"], PAPER["fold_deg"], "o", mfc="none", mec="k", ms=9, label="1:2 point (paper)")
    b.plot(PAPER["offset"], PAPER["frequency_ratio_L"], "o", mfc="none", mec="k", ms=9)
    c.axhline(0.0, color="0.5", lw=0.8)
    a.set_ylabel(r"fold angle $\phi$ [deg]")
    b.set_ylabel("normalized frequency")
    c.set_ylabel(r"$\Delta_{12} = (\omega_H - 2\omega_L)/\omega_0$")
    for ax, t in ((a, "a) simultaneous neutrality"), (b, "b) frequency branches"), (c, "c) 1:2 detuning")):
        ax.set_xlabel(r"offset $\epsilon_A$")
        ax.set_title(t, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_fig15(study: DoubleHopfStudy):
    """Fig. 15 (a) singular values, (b) parameter samples. Needs a point."""
    u, p = study.unfolding, study.point
    fig, (a, b) = subplots(1, 2, figsize=(10, 4.2))
    k = np.arange(1, 4)
    a.semilogy(k - 0.08, u.scaled, "ks", label="scaled (ours)")
    a.semilogy(k + 0.08, PAPER["singular_values_scaled"], "o", mfc="none", mec="k", label="scaled (paper)")
    a.semilogy(k - 0.08, u.raw, "s", color="tab:gray", label="raw (ours)")
    a.set_xticks(k)
    a.set_xlabel("index")
    a.set_ylabel("singular value")
    a.set_title(f"a) scaled singular values (condition {u.condition_scaled:.0f}; paper ~146)", fontsize=10)
    a.grid(alpha=0.3, which="both")
    a.legend(fontsize=8)
    S = u.samples
    b.plot(S[:, 0], np.degrees(S[:, 1]), "o", color="tab:green", label="chart samples")
    if study.chart_check is not None:
        P = study.chart_check.points
        b.plot(P[:, 0], np.degrees(P[:, 1]), "+", color="tab:purple", ms=8, label="off-sample checks")
    b.plot(p.offset, p.fold_deg, "k*", ms=12, label="1:2 point")
    if study.high.points:
        X = study.high.x
        b.plot(X[:, 0], np.degrees(X[:, 1]), **STYLE["high"], lw=1.0, label="high-angle curve")
    b.set_xlim(S[:, 0].min() - 0.02, S[:, 0].max() + 0.02)
    b.set_ylim(np.degrees(S[:, 1]).min() - 1.0, np.degrees(S[:, 1]).max() + 1.0)
    b.set_xlabel(r"offset $\epsilon_A$")
    b.set_ylabel(r"fold angle $\phi$ [deg]")
    b.set_title("b) parameter samples", fontsize=10)
    b.grid(alpha=0.3)
    b.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4)
    fig.tight_layout()
    return fig


def write_figures(study: DoubleHopfStudy, out_dir: str | Path) -> list[Path]:
    """Write fig13_double_hopf.png and (with a point) fig15_unfolding.png; returns the paths."""
    out = [save_figure(plot_fig13(study), Path(out_dir) / "fig13_double_hopf.png", dpi=130)]
    if study.point is not None:
        out.append(save_figure(plot_fig15(study), Path(out_dir) / "fig15_unfolding.png", dpi=130))
    return out
