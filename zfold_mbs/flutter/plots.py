"""Flutter figures: V-g, V-f (Eq. 32) and root loci (Eq. 30) of a :class:`FlutterStudy`.

Axes use V* = U / (b omega0) and f* = |Im lam| / omega0 when the card has a
reference frequency, else U [m/s] and |Im lam| [rad/s]; the unit is in every
label. Inert branches (no damping at all) are drawn dashed, neutral points
as stars, the controlling one larger; branches starting above twice the
highest neutral frequency are left out (they flatten the relevant ones; the
data files keep every branch). Figures are made through the object API (`zfold_mbs.figures`): no backend is
selected, so they render on a machine without a display and in notebooks.
Figures are returned, not saved: write them with ``zfold_mbs.io.save_figure``.
"""
from __future__ import annotations

import numpy as np

from analyses.flutter import vg_vf
from zfold_mbs.figures import subplots

__all__ = ["root_locus_figure", "vg_figure", "vf_figure"]



def _speed_axis(study):
    w0 = study.coupled.omega0
    if w0 is None:
        return study.speeds, "U [m/s]", 1.0
    scale = 1.0 / (study.coupled.semichord * w0)
    return study.speeds * scale, "V* = U / (b omega0) [-]", scale


def _shown(study) -> list[int]:
    """Branches drawn: those starting below twice the highest neutral frequency (or, without
    crossings, twice the 4th-lowest branch frequency), so the fast in-plane and hinge roots do
    not flatten the flutter-relevant ones; at least the four lowest."""
    freqs = np.array([b.frequency_first for b in study.branches])
    crossing = [b.neutral_frequency for b in study.branches if b.neutral_frequency is not None]
    ref = max(crossing) if crossing else np.sort(freqs)[min(3, freqs.size - 1)]
    keep = set(np.flatnonzero(freqs <= 2.0 * ref)) | set(np.argsort(freqs)[:4])
    return sorted(int(j) for j in keep)


def _style(study, j):
    b = study.branches[j]
    return dict(ls="--" if b.status == "inert" else "-", lw=1.0 if b.status == "inert" else 1.6,
                label=b.label if b.label == b.ancestor else f"{b.label} ({b.ancestor})")


def _stars(ax, study, y_of):
    x_scale = _speed_axis(study)[2]
    for b in study.branches:
        if b.neutral_speed is None:
            continue
        big = b.label == study.controlling_label
        ax.plot(b.neutral_speed * x_scale, y_of(b), "k*", ms=12 if big else 8, zorder=5)


def vg_figure(study):
    """V-g diagram: g_j = Re lam / |Im lam| against speed (Eq. 32)."""
    x, xlabel, _ = _speed_axis(study)
    data = vg_vf(study.result.tracked)
    fig, ax = subplots(figsize=(6.4, 4.2))
    for j in _shown(study):
        ax.plot(x, data.damping[j], **_style(study, j))
    ax.axhline(0.0, color="0.5", lw=0.8)
    _stars(ax, study, lambda b: 0.0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("g = Re lam / |Im lam| [-]")
    ax.set_title(_title(study, "V-g"))
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def vf_figure(study):
    """V-f diagram: |Im lam| (or |Im lam| / omega0) against speed (Eq. 32)."""
    x, xlabel, _ = _speed_axis(study)
    w0 = study.coupled.omega0
    data = vg_vf(study.result.tracked, w0)
    fig, ax = subplots(figsize=(6.4, 4.2))
    for j in _shown(study):
        ax.plot(x, data.frequency[j], **_style(study, j))
    _stars(ax, study, lambda b: b.neutral_frequency / (w0 or 1.0))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("f* = |Im lam| / omega0 [-]" if w0 else "|Im lam| [rad/s]")
    ax.set_title(_title(study, "V-f"))
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def root_locus_figure(study):
    """Root loci of the tracked branches in the (Re lam, Im lam) plane, normalized by omega0 if given."""
    w0 = study.coupled.omega0 or 1.0
    unit = "/ omega0 [-]" if study.coupled.omega0 else "[rad/s]"
    lam = study.result.tracked.eigenvalues / w0
    fig, ax = subplots(figsize=(6.4, 4.8))
    for j in _shown(study):
        line, = ax.plot(lam[j].real, lam[j].imag, **_style(study, j))
        ok = np.flatnonzero(np.isfinite(lam[j]))
        if ok.size:
            ax.plot(lam[j, ok[0]].real, lam[j, ok[0]].imag, "o", color=line.get_color(), ms=4)
    ax.axvline(0.0, color="0.5", lw=0.8)
    for b in study.branches:  # neutral roots sit on the imaginary axis
        if b.neutral_frequency is not None:
            big = b.label == study.controlling_label
            ax.plot(0.0, b.neutral_frequency / w0, "k*", ms=12 if big else 8, zorder=5)
    ax.set_xlabel(f"Re lam {unit}   (o: lowest speed)")
    ax.set_ylabel(f"Im lam {unit}")
    ax.set_title(_title(study, "root locus"))
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def _title(study, what: str) -> str:
    conf = study.card.configuration
    order = "full-order wake" if study.full_order else f"r_w = {study.primitives.n_w}"
    return f"{study.card.model.name} {what}: eps_A = {conf.offset:g}, phi = {conf.fold_deg:g} deg, {order}"
