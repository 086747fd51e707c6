"""Figures of the flutter map in the manner of the paper's Figs. 8, G1 and G2 (Sec. IV A, Appendix G).

One column per structural-axis offset: the top panel shows the envelope V_f*
(Eq. 31) and the two continued branch speeds V_L0*, V_H0* against fold angle;
the bottom panel the critical frequency f_f* = |omega_f| / omega_0 with the
controlling branch marked, and the L/H neutral frequencies behind it.
Located switches of the controlling branch are dotted vertical lines.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from zfold_mbs.io import save_figure
from zfold_mbs.studies.flutter_map import FlutterMap
from zfold_mbs.figures import subplots

__all__ = ["figure_sets", "plot_slices", "write_figures"]

COLORS = {"L": "tab:blue", "H": "tab:red"}


def _nan(x):
    return np.nan if x is None else x


def figure_sets(offsets: Sequence[float]) -> dict[str, tuple[float, ...]]:
    """Figure name -> offsets: Fig. 8 (four representative offsets), G1 and G2 (three each).

    For the paper's six offsets: fig8 = (-0.35, -0.25, -0.20, -0.10), figG1 = (-0.35, -0.30, -0.25),
    figG2 = (-0.20, -0.15, -0.10). Other grids get one figure per group of three offsets.
    """
    offs = tuple(offsets)
    if len(offs) == 6:
        return {"fig8": (offs[0], offs[2], offs[3], offs[5]), "figG1": offs[:3], "figG2": offs[3:]}
    return {f"slices_{i // 3 + 1}": offs[i:i + 3] for i in range(0, len(offs), 3)}


def plot_slices(fmap: FlutterMap, offsets: Sequence[float], title: str = ""):
    """A matplotlib figure: 2 rows (V*, f*) x one column per offset."""

    n = len(offsets)
    fig, axes = subplots(2, n, figsize=(3.6 * n, 5.6), sharex=True, squeeze=False)
    for col, e in enumerate(offsets):
        pts = fmap.slice(e)
        phi = np.array([p.fold_deg for p in pts])
        ax_v, ax_f = axes[0, col], axes[1, col]
        for name in ("L", "H"):
            v = np.array([_nan(getattr(p, name).neutral_speed_vstar) for p in pts], dtype=float)
            f = np.array([_nan(getattr(p, name).frequency_ratio) for p in pts], dtype=float)
            ax_v.plot(phi, v, "--", color=COLORS[name], lw=1.0, alpha=0.7, label=f"$V^*_{{{name},0}}$")
            ax_f.plot(phi, f, "--", color=COLORS[name], lw=1.0, alpha=0.5, label=f"$f^*_{name}$")
        vf = np.array([_nan(p.flutter_speed_vstar) for p in pts], dtype=float)
        ff = np.array([_nan(p.flutter_frequency_ratio) for p in pts], dtype=float)
        ax_v.plot(phi, vf, "k-", lw=1.6, label="$V_f^*$ (envelope)")
        ax_f.plot(phi, ff, "k-", lw=0.8, alpha=0.6)
        for name in ("L", "H"):
            sel = np.array([p.controlling_branch == name for p in pts])
            if sel.any():
                ax_f.plot(phi[sel], ff[sel], "o", color=COLORS[name], ms=5, label=f"controlling {name}")
                ax_v.plot(phi[sel], vf[sel], "o", color=COLORS[name], ms=4)
        for s in fmap.switches:
            if abs(s.offset - pts[0].offset) < 1e-12:
                for ax in (ax_v, ax_f):
                    ax.axvline(s.fold_deg, color="0.4", ls=":", lw=0.9)
        ax_v.set_title(rf"$\epsilon_A = {pts[0].offset:+.2f}$")
        ax_f.set_xlabel(r"fold angle $\phi$ [deg]")
        if col == 0:
            ax_v.set_ylabel(r"$V^* = U / (b\,\omega_0)$")
            ax_f.set_ylabel(r"$|\omega| / \omega_0$")
        for ax in (ax_v, ax_f):
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7, loc="best")
    axes[1, 0].legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def write_figures(fmap: FlutterMap, out_dir: str | Path, card_name: str = "") -> list[Path]:
    """Write the slice figures (PNG) for the map's offsets; returns the paths."""

    out = []
    for name, offs in figure_sets(fmap.grid.offsets).items():
        fig = plot_slices(fmap, offs, title=f"{card_name}: flutter speed and critical frequency".strip(": "))
        out.append(save_figure(fig, Path(out_dir) / f"{name}.png", dpi=130))
    return out
