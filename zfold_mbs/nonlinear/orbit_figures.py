"""Figures of the periodic-orbit study (paper Figs. 20-22).

fig20  the two orbits: z_L and z_H planes of a,b) the high-frequency-dominant and c,d) the mixed orbit
fig21  Floquet multipliers of both orbits with the unit circle (and an enlargement near 1)
fig_time_domain  Exudyn + UVLM B3 tip twist and its growth against the linear rates (``--time-domain``)
fig22  cubic-hinge sweep: a) log10 |coefficient|, b) phases, c) r_L(beta) - r_L(0), d) r_H(beta) - r_H(0)
       along the representative trajectory
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from zfold_mbs.figures import subplots
from zfold_mbs.io import save_figure
from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES

__all__ = ["time_domain_figure", "write_figures"]


def _fig20(study):
    fig, axes = subplots(2, 2, figsize=(9, 8))
    for row, (orb, name) in enumerate(((study.high, "high-frequency dominant"), (study.mixed, "mixed phase locked"))):
        z = orb.orbit.z
        for col, (j, lab) in enumerate(((0, "z_L"), (1, "z_H"))):
            ax = axes[row][col]
            ax.plot(z[:, j].real, z[:, j].imag)
            ax.plot(z[0, j].real, z[0, j].imag, "o")
            ax.set_xlabel(f"Re {lab}")
            ax.set_ylabel(f"Im {lab}")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{'abcd'[2 * row + col]}) {name}: {lab}", fontsize=9)
    fig.tight_layout()
    return fig


def _fig21(study):
    fig, axes = subplots(1, 2, figsize=(10, 4.5))
    th = np.linspace(0, 2 * np.pi, 400)
    for ax, (orb, name) in zip(axes, ((study.high, "a) high-frequency dominant"), (study.mixed, "b) mixed"))):
        m = orb.orbit.multipliers
        ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8)
        ax.plot(m.real, m.imag, "x", ms=9)
        ax.set_aspect("equal")
        ax.set_xlabel("Re rho_F")
        ax.set_ylabel("Im rho_F")
        ax.set_title(f"{name}: max nontrivial |rho| = {orb.orbit.largest_nontrivial_modulus:.6f}", fontsize=9)
    fig.tight_layout()
    return fig


def _fig22(study):
    fig, axes2 = subplots(2, 2, figsize=(11, 8))
    axes = [axes2[0][0], axes2[0][1], axes2[1][0], axes2[1][1]]
    sweep = study.hinge_sweep
    rows = sweep.rows
    x = np.arange(len(COEFFICIENT_NAMES))
    width = 0.8 / len(rows)
    for i, r in enumerate(rows):
        c = np.array([complex(*r["coefficients"][k]) for k in COEFFICIENT_NAMES])
        axes[0].bar(x + i * width, np.log10(np.abs(c)), width, label=f"beta {r['beta']:g}")
        axes[1].bar(x + i * width, np.angle(c), width, label=f"beta {r['beta']:g}")
    for ax, lab in ((axes[0], "log10 |coefficient|"), (axes[1], "phase [rad]")):
        ax.set_xticks(x + 0.4 - width / 2, [k.replace("_", "") for k in COEFFICIENT_NAMES])
        ax.set_ylabel(lab)
        ax.legend(fontsize=7)
    betas = sorted(sweep.r)
    r0 = sweep.r[betas[0]]
    for j, (ax, lab) in enumerate(((axes[2], "c) r_L - r_L(beta = 0)"), (axes[3], "d) r_H - r_H(beta = 0)"))):
        for b in betas[1:]:
            ax.plot(sweep.tau, sweep.r[b][:, j] - r0[:, j], label=f"beta {b:g}")
        ax.set_xlabel("tau = omega0 t")
        ax.set_title(lab, fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def time_domain_figure(td: dict, histories: dict, out_dir: Path) -> Path:
    """fig_time_domain.png: simulated B3 tip twist, and abs(tip twist) on a log scale with
    exp(sigma t) of the undamped full-wake and 26-state eigenvalues through the first window."""
    t, y = histories["t"], histories["tip3_twist_deg"]
    fig, (a, b) = subplots(1, 2, figsize=(12, 4))
    a.plot(t, y, lw=0.5)
    a.set_xlabel("t [s]")
    a.set_ylabel("B3 tip twist [deg]")
    a.set_title(f"a) Exudyn + UVLM at U = {td['speed_m_s']:.4f} m/s", fontsize=9)
    b.semilogy(t, np.abs(y) + 1e-12, lw=0.3, label="simulation")
    a0 = td["simulation"]["B3 tip twist"]["amplitude_first_window_deg"]
    for key, lab in (("undamped_eigenvalues_full_wake", "linear, full wake"),
                     ("undamped_eigenvalues_26_state", "26-state / normal form")):
        sigma = td[key][td["started_along"]][0]
        b.semilogy(t, a0 * np.exp(sigma * (t - 3.5)), "--", label=f"{lab}: sigma {sigma:.4f} 1/s")
    b.set_xlabel("t [s]")
    b.set_ylim(a0 / 10, 2 * np.abs(y).max())
    b.legend(fontsize=8)
    b.set_title("b) abs(tip twist) and linear growth", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, Path(out_dir) / "fig_time_domain.png", dpi=90)


def write_figures(study, out_dir: Path) -> list[Path]:
    """Write fig20.png .. fig22.png into ``out_dir``; returns the paths."""
    out_dir = Path(out_dir)
    figs = {"fig20.png": _fig20(study), "fig21.png": _fig21(study), "fig22.png": _fig22(study)}
    return [save_figure(fig, out_dir / name, dpi=90) for name, fig in figs.items()]
