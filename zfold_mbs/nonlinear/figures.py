"""Figures of the local nonlinear study (paper Figs. 14, 16-19).

fig14  coefficient magnitudes (log10) and phases, ours and the paper's Table 5
fig16  quotient trajectory at P_s (P0's normal form unfolded there): amplitudes (r_L, r_H) and the resonant phase on the unit circle
fig17  r_L - r_L(0), r_H and (cos psi, sin psi) against tau = omega0 t
fig18  reconstruction at P0: complete records and the terminal 18 reference cycles
fig19  the same at P_s (P0's normal form unfolded)
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from zfold_mbs.figures import subplots
from zfold_mbs.io import save_figure
from zfold_mbs.nonlinear.model import OBSERVATIONS
from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES, PAPER_TABLE5
from zfold_mbs.nonlinear.reconstruction import Reconstruction

__all__ = ["write_figures"]

TERMINAL_CYCLES = 18


def _fig14(study):
    fig, (a, b) = subplots(1, 2, figsize=(10, 4))
    x = np.arange(len(COEFFICIENT_NAMES))
    ours = np.array([study.p0.coefficients[k] for k in COEFFICIENT_NAMES])
    paper = np.array([PAPER_TABLE5[k] for k in COEFFICIENT_NAMES])
    a.bar(x - 0.2, np.log10(np.abs(ours)), 0.4, label="ours")
    a.bar(x + 0.2, np.log10(np.abs(paper)), 0.4, label="paper Table 5")
    b.bar(x - 0.2, np.angle(ours), 0.4, label="ours")
    b.bar(x + 0.2, np.angle(paper), 0.4, label="paper Table 5")
    for ax, lab in ((a, "log10 |coefficient|"), (b, "phase [rad]")):
        ax.set_xticks(x, [k.replace("_", "") for k in COEFFICIENT_NAMES])
        ax.set_ylabel(lab)
        ax.legend(fontsize=8)
    a.set_title(f"a) magnitudes, beta = {study.p0.model.restoring.beta:g}")
    b.set_title("b) phases (gauge dependent: see the invariants)")
    fig.tight_layout()
    return fig


def _fig16(rec: Reconstruction):
    rL, rH, psi = rec.quotient
    fig, (a, b) = subplots(1, 2, figsize=(9, 4))
    a.plot(rL, rH)
    a.plot(rL[0], rH[0], "o", label="start")
    a.set_xlabel("r_L")
    a.set_ylabel("r_H")
    a.set_title("a) modal amplitudes")
    a.legend(fontsize=8)
    th = np.linspace(0, 2 * np.pi, 200)
    b.plot(np.cos(th), np.sin(th), color="0.8")
    b.plot(np.cos(psi), np.sin(psi))
    b.plot(np.cos(psi[0]), np.sin(psi[0]), "o")
    b.set_aspect("equal")
    b.set_xlabel("cos psi")
    b.set_ylabel("sin psi")
    b.set_title("b) resonant phase psi = theta_H - 2 theta_L")
    fig.tight_layout()
    return fig


def _fig17(rec: Reconstruction, omega0: float):
    rL, rH, psi = rec.quotient
    tau = omega0 * rec.times
    fig, axes = subplots(3, 1, figsize=(7, 7), sharex=True)
    axes[0].plot(tau, rL - rL[0])
    axes[0].set_ylabel("r_L - r_L(0)")
    axes[1].plot(tau, rH)
    axes[1].set_ylabel("r_H")
    axes[2].plot(tau, np.cos(psi), label="cos psi")
    axes[2].plot(tau, np.sin(psi), label="sin psi")
    axes[2].legend(fontsize=8)
    axes[2].set_xlabel("tau = omega0 t")
    for ax in axes:
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    fig.tight_layout()
    return fig


def _reconstruction_fig(rec: Reconstruction, omega0: float, title: str):
    fig, axes = subplots(3, 2, figsize=(11, 7))
    t = rec.times
    tail = t >= t[-1] - TERMINAL_CYCLES * 2 * np.pi / omega0
    for i, name in enumerate(OBSERVATIONS):
        for j, sel in enumerate((slice(None), tail)):
            ax = axes[i, j]
            ax.plot(t[sel], np.degrees(rec.y26[i, sel]), label="26-state")
            ax.plot(t[sel], np.degrees(rec.ynf[i, sel]), "--", label="normal form")
            ax.set_ylabel(f"{name} [deg]")
            if i == 0:
                ax.set_title(("complete record" if j == 0 else f"terminal {TERMINAL_CYCLES} reference cycles")
                             + f" ({title})", fontsize=10)
                ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def write_figures(study, out_dir: Path) -> list[Path]:
    """Write fig14.png, fig16.png .. fig19.png into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    w0 = study.p0.model.omega0
    figs = {
        "fig14.png": _fig14(study),
        "fig16.png": _fig16(study.rec_ps_unfolded),
        "fig17.png": _fig17(study.rec_ps_unfolded, w0),
        "fig18.png": _reconstruction_fig(study.rec_p0, w0, "P0"),
        "fig19.png": _reconstruction_fig(study.rec_ps_unfolded, w0, "P_s, unfolded P0 form"),
    }
    return [save_figure(fig, out_dir / name, dpi=90) for name, fig in figs.items()]
