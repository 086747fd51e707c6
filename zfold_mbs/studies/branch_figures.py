"""Branch figures of an offset slice (paper Sec. IV B-C, Eq. 30-34, Figs. 9-12).

At one structural-axis offset (default -0.25) and a few fold angles around the
switches of the controlling branch (default the paper's 6.25, 12.5 and
13.125 deg, the H -> L -> H sequence) each configuration gets a flutter study
(``zfold_mbs.flutter.study``; reduced wake of the card; crossings and L/H names
by the wing's one rule, ``zfold_mbs.flutter.rule``, as in ``zfold flutter`` and
the map). From it:

* Fig. 9 -- root loci: every tracked positive-imaginary branch over the
  speed sweep in the (Re lam, Im lam) / omega0 plane, L and H highlighted,
  an inset zoomed on the first neutral crossing, stars at the neutral roots
  of L and H (filled and larger: the controlling one). The stars are the
  refined neutral roots (Re lam = 0 to the Newton tolerance), not sweep samples.
* Fig. 10 -- V-g and V-f (Eq. 32): g = Re lam / |Im lam|, f* = |Im lam| / omega0
  against V* = U / (b omega0).
* Fig. 11 -- the controlling root's left-right participation (Eq. 33) over
  {B1, B2, B3, J12, J23, wake} and structural energy shares (Eq. 34) over
  {B1, B2, B3, J12, J23}, grouped bars, one bar per fold angle.
* Fig. 12 -- the L and H low-speed ancestors at the valley configuration (the
  L-controlled fold angle, else the middle one): the q-part of the branch's
  right eigenvector at the first (lowest) sweep speed, V* ~ 0.4, rotated by one
  phase factor so that its largest coordinate is real and positive; the real
  part is the displayed shape, without its in-plane (IP) coordinates (their
  chordwise motion, metres per unit q outboard, would hide bending and twist
  at a common amplification; their energy stays in the colours). Station
  motion is du_dq q and dtheta_dq q (``zfold_mbs.structure.basis``), the aerodynamic
  surface follows the attachment map (``AttachedLattice.J_corners``). Each
  component is drawn as a flat rectangular beam (0.3 c wide, along the
  deformed section chord) and the lattice as a light wireframe; the
  amplification is set per panel: surface motion at most 12 % of the span and
  section rotations at most 0.35 rad.

Strain-energy density (Fig. 12). Per beam element between stations a, b of a
component (length h): the section curvature vector kappa = R0_a^T (theta_b -
theta_a) / h from the linear station rotations (exact for the two-node
geometrically exact elements, which have constant curvature per element at
first order), and

    e = 1/2 (EI_out |kappa_x|^2 + GJ |kappa_y|^2 + EI_in |kappa_z|^2)    [J/m per unit q^2]

(axes of the section frame: chordwise, along the beam, normal). This is the
bending-torsion energy only: the shear and axial energies of the penalty-stiff
section (EA, GA) are left out, so the element sum need not
equal the component energy 1/2 q^H K_Bi q of Eq. (34) exactly (the JSON
records both; on the baseline card they agree to 1e-5 relative, so the
left-out shear/axial part is negligible for these bending-torsion vectors).

Public API
----------
DEFAULT_OFFSET, DEFAULT_FOLDS_DEG, folds_around_switches(switches, offset)
branch_cases(card, offset, folds_deg, speed_count=None) -> list[FlutterStudy]
root_locus_data(study), vg_vf_data(study), shares_data(study), ancestor_shape(study, label)
element_energy_density(structure, q) -> (n_elements_total,), stations (a, b)
branch_figures(card, out_dir, ...) -> BranchFigures (writes PNGs + branch_figures.json)
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from zfold_mbs import io
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError
from zfold_mbs.figures import new_figure, subplots
from zfold_mbs.studies.slice_defaults import DEFAULT_FOLDS_DEG, DEFAULT_OFFSET

__all__ = ["DEFAULT_FOLDS_DEG", "DEFAULT_OFFSET", "GROUPS", "AncestorShape", "BranchFigures", "ancestor_shape",
           "branch_cases", "branch_figures", "element_energy_density", "fix_phase", "folds_around_switches",
           "root_locus_data", "shares_data", "vg_vf_data"]

GROUPS = ("B1", "B2", "B3", "J12", "J23", "wake")
BEAM_WIDTH = 0.3        # drawn beam width [chords]
DISPLAY_FRACTION = 0.12  # max displayed out-of-plane displacement / span
DISPLAY_ROTATION = 0.35  # max displayed section rotation [rad] (the drawing is linear in q)


# ----------------------------------------------------------------------------
# fold angles
# ----------------------------------------------------------------------------
def folds_around_switches(switches: Sequence[Mapping], offset: float, *, tol: float = 1e-9) -> tuple[float, ...]:
    """Fold angles [deg] around the controlling-branch switches of one offset slice.

    `switches` are the ``switches`` records of ``flutter_map.json`` ({"offset", "fold_deg",
    "from", "to"}). With two or more switches s1 < s2 on the slice: (s1 - d, (s1 + s2) / 2,
    s2 + d), d = max((s2 - s1) / 4, 0.25 deg) (a quarter of the interval outside each switch);
    with one: (s1 - 0.5, s1 + 0.5) deg.
    """
    s = sorted(float(w["fold_deg"]) for w in switches if abs(float(w["offset"]) - offset) <= tol)
    if not s:
        raise InputError(f"switches: none on the offset {offset:g} slice")
    if len(s) == 1:
        folds = (s[0] - 0.5, s[0] + 0.5)
    else:
        d = max(0.25 * (s[1] - s[0]), 0.25)
        folds = (s[0] - d, 0.5 * (s[0] + s[1]), s[1] + d)
    return tuple(min(max(f, 0.0), 89.9) for f in folds)


# ----------------------------------------------------------------------------
# studies
# ----------------------------------------------------------------------------
def branch_cases(card: Card, offset: float = DEFAULT_OFFSET, folds_deg: Sequence[float] = DEFAULT_FOLDS_DEG,
                 speed_count: int | None = None) -> list:
    """One reduced-wake flutter study per fold angle (card speed range, `speed_count` points)."""
    from zfold_mbs.flutter.study import flutter_study

    if len(folds_deg) == 0:
        raise InputError("folds: give at least one fold angle")
    f = card.flutter
    speeds = np.linspace(f.speed_min, f.speed_max, speed_count or f.speed_count)
    out = []
    for fold in folds_deg:
        st = flutter_study(card.with_configuration(offset=offset, fold_deg=fold), speeds=speeds)
        if st.flutter_speed is None:
            raise InputError(f"flutter: no crossing at offset {offset:g}, fold {fold:g} deg in "
                             f"[{f.speed_min:g}, {f.speed_max:g}] m/s")
        out.append(st)
    return out


def _lh(study) -> dict[str, object]:
    return {b.label: b for b in study.branches if b.label in ("L", "H")}


def root_locus_data(study) -> dict:
    """Fig. 9 data: per branch Re, Im lam / omega0 over the sweep; neutral roots of L and H."""
    w0 = study.coupled.omega0
    lam = study.result.tracked.eigenvalues / w0
    neutral = {}
    for lab, b in _lh(study).items():
        if b.neutral_speed is not None:
            p = study.result.neutral[b.branch]
            neutral[lab] = {"re": p.eigenvalue.real / w0, "im": abs(p.eigenvalue.imag) / w0,
                            "vstar": study.vstar(p.speed)}
    return {"vstar": study.speeds / (study.coupled.semichord * w0),
            "branches": [{"label": b.label, "ancestor": b.ancestor, "re": lam[b.branch].real,
                          "im": np.abs(lam[b.branch].imag)} for b in study.branches],
            "neutral": neutral, "controlling": study.controlling_label}


def vg_vf_data(study) -> dict:
    """Fig. 10 data (Eq. 32): g = Re lam / |Im lam| and f* = |Im lam| / omega0 per branch."""
    from analyses.flutter import vg_vf

    d = vg_vf(study.result.tracked, study.coupled.omega0)
    return {"vstar": study.speeds / (study.coupled.semichord * study.coupled.omega0),
            "branches": [{"label": b.label, "g": d.damping[b.branch], "f": d.frequency[b.branch]}
                         for b in study.branches]}


def shares_data(study) -> dict:
    """Fig. 11 data: Eq. (33) participation and Eq. (34) energy shares of the controlling root."""
    b = study.branch(study.controlling_label)
    return {"label": b.label, "vstar": study.vstar(b.neutral_speed),
            "frequency_ratio": study.frequency_ratio(b.neutral_frequency),
            "participation": dict(b.participation), "energy": dict(b.energy)}


# ----------------------------------------------------------------------------
# ancestor shapes
# ----------------------------------------------------------------------------
def _elements(structure) -> list[tuple[int, int, int]]:
    """(component, station a, station b) of every beam element, root to tip."""
    geo = structure.stations
    out = []
    for k in range(structure.card.n_components):
        st = geo.stations(k)
        out.extend((k, int(a), int(b)) for a, b in zip(st[:-1], st[1:]))
    return out


def element_energy_density(structure, q: np.ndarray) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """Bending-torsion strain-energy density per element [J/m per unit q^2] (module docstring).

    Parameters
    ----------
    structure : zfold_mbs.structure.basis.StructuralModel
    q : (n_q,) real or complex displacement coordinates

    Returns
    -------
    density : (n_el,) ; elements : list of (component, station a, station b)
    """
    q = np.asarray(q)
    if q.shape != (structure.n_q,):
        raise InputError(f"q: expected shape ({structure.n_q},), got {q.shape}")
    geo = structure.stations
    th = np.einsum("nik,k->ni", structure.dtheta_dq, q)
    els = _elements(structure)
    dens = np.empty(len(els))
    for i, (k, a, b) in enumerate(els):
        comp = structure.card.components[k]
        h = float(np.linalg.norm(geo.r0[b] - geo.r0[a]))
        kappa = geo.R0[a].T @ (th[b] - th[a]) / h
        dens[i] = 0.5 * (comp.ei_out * abs(kappa[0]) ** 2 + comp.gj * abs(kappa[1]) ** 2
                         + comp.ei_in * abs(kappa[2]) ** 2)
    return dens, els


def fix_phase(q: np.ndarray) -> np.ndarray:
    """q / q_i with i = argmax |q|: one complex factor making the largest coordinate 1 (real, positive).

    The result does not depend on the phase or scale of the eigenvector it came from."""
    q = np.asarray(q, dtype=complex)
    i = int(np.argmax(np.abs(q)))
    if q[i] == 0:
        raise InputError("q: the displacement part of the eigenvector is zero")
    return q / q[i]


@dataclass(frozen=True, eq=False)
class AncestorShape:
    """A low-speed ancestor of branch `label` (Fig. 12).

    q : (n_q,) complex, phase-fixed (largest |q_i| real positive), unit max modulus
    vstar : speed of the eigenvector [-]; frequency_ratio : Im lam / omega0 there
    drawn : (n_q,) real, the drawn coordinates: Re q with the in-plane (IP) entries zeroed
    displacement, rotation : (n_st, 3) station motion of ``drawn`` [m], [rad] per unit amplitude
    density : (n_el,) element energy density of q [J/m]; elements : (component, a, b)
    element_energy : {B1..} sum of density * h per component [J]; block_energy : 1/2 q^H K_Bi q [J]
    """

    label: str
    q: np.ndarray
    vstar: float
    frequency_ratio: float
    drawn: np.ndarray
    displacement: np.ndarray
    rotation: np.ndarray
    density: np.ndarray
    elements: list
    element_energy: dict
    block_energy: dict


def ancestor_shape(study, label: str) -> AncestorShape:
    """The ancestor of branch `label` at the first sweep speed (module docstring)."""
    sm = study.coupled.structure
    b = study.branch(label)
    lam, v, _ = study.result.tracked.pair(b.branch, 0)
    q = fix_phase(v[: sm.n_q])
    # in-plane vectors move the whole outboard wing chordwise (metres per unit q, against
    # centimetres of bending and twist); drawn at a common amplification they would hide both,
    # so the geometry omits them. Their strain energy stays in the colours (EI_in term).
    qr = np.where([lab.startswith("IP") for lab in sm.labels], 0.0, q.real)
    dens, els = element_energy_density(sm, q)
    geo = sm.stations
    el_e: dict[str, float] = {}
    for d, (k, a, bb) in zip(dens, els):
        el_e[f"B{k + 1}"] = el_e.get(f"B{k + 1}", 0.0) + d * float(np.linalg.norm(geo.r0[bb] - geo.r0[a]))
    blk = {g: 0.5 * float(np.real(np.vdot(q, K @ q))) for g, K in sm.block_stiffness.items()}
    return AncestorShape(label=label, q=q, vstar=float(study.vstar(study.speeds[0])),
                         frequency_ratio=abs(lam.imag) / study.coupled.omega0, drawn=qr,
                         displacement=np.einsum("nik,k->ni", sm.du_dq, qr),
                         rotation=np.einsum("nik,k->ni", sm.dtheta_dq, qr),
                         density=dens, elements=els, element_energy=el_e, block_energy=blk)


def _surface(study, shape: AncestorShape, amp: float) -> list[np.ndarray]:
    att = study.coupled.attached
    return [np.asarray(c) + amp * np.einsum("uvik,k->uvi", J, shape.drawn)
            for c, J in zip(att.lattice.corners, att.J_corners)]


# ----------------------------------------------------------------------------
# figures
# ----------------------------------------------------------------------------

_COLORS = {"L": "C0", "H": "C3"}


def _case_title(study) -> str:
    c = study.card.configuration
    return f"phi = {c.fold_deg:g} deg: {study.controlling_label} controls, f* = {study.flutter_frequency_ratio:.4f}"


def fig_root_loci(studies):
    """Fig. 9: tracked root loci with first-crossing insets."""
    fig, axs = subplots(1, len(studies), figsize=(4.6 * len(studies), 4.4), squeeze=False)
    for ax, st in zip(axs[0], studies):
        d = root_locus_data(st)
        for br in d["branches"]:
            lab = br["label"]
            kw = dict(color=_COLORS[lab], lw=1.8, label=lab) if lab in _COLORS else dict(color="0.65", lw=0.8)
            ax.plot(br["re"], br["im"], **kw)
        ax.axvline(0.0, color="k", lw=0.6)
        ctrl = d["controlling"]
        first = d["neutral"][ctrl]
        # global window: the spectrum up to 1.6 x the highest L/H frequency of the sweep
        ymax = 1.6 * max(np.nanmax(br["im"]) for br in d["branches"] if br["label"] in _COLORS)
        pts = np.concatenate([br["re"][br["im"] <= ymax] for br in d["branches"]])
        pts = pts[np.isfinite(pts)]
        pad = 0.05 * (pts.max() - pts.min())
        ax.set_xlim(pts.min() - pad, pts.max() + pad)
        ax.set_ylim(0.0, ymax)
        ins = ax.inset_axes([0.58, 0.55, 0.38, 0.36])  # upper right: unstable high-frequency side, usually empty
        for br in d["branches"]:
            if br["label"] in _COLORS:
                ins.plot(br["re"], br["im"], ".-", color=_COLORS[br["label"]], lw=1.2, ms=3)
        for lab, p in d["neutral"].items():
            big = lab == ctrl
            for a in (ax, ins):
                a.plot(p["re"], p["im"], "*", color=_COLORS[lab], mec="k", ms=13 if big else 8,
                       mfc=_COLORS[lab] if big else "w", zorder=5)
        ins.axvline(0.0, color="k", lw=0.6)
        span = 0.05 * first["im"]
        ins.set_xlim(-span, span)
        ins.set_ylim(first["im"] - 2 * span, first["im"] + 2 * span)
        ins.tick_params(labelsize=6)
        ins.set_title(f"first crossing: {ctrl}, V* = {first['vstar']:.3f}", fontsize=7)
        ax.set_xlabel("Re lam / omega0 [-]")
        ax.set_ylabel("Im lam / omega0 [-]")
        ax.set_title(_case_title(st), fontsize=9)
        ax.legend(fontsize=8, loc="lower left")
        ax.grid(alpha=0.3)
    fig.suptitle(f"Fig. 9: tracked root loci, eps_A = {studies[0].card.configuration.offset:g} "
                 "(stars: neutral roots; filled: controlling)", fontsize=10)
    fig.tight_layout()
    return fig


def fig_vg_vf(studies):
    """Fig. 10: V-g and V-f diagrams (Eq. 32)."""
    n = len(studies)
    fig, axs = subplots(2, n, figsize=(4.6 * n, 6.4), squeeze=False, sharex="col")
    for c, st in enumerate(studies):
        d = vg_vf_data(st)
        rl = root_locus_data(st)
        lh = [br for br in d["branches"] if br["label"] in _COLORS]
        for br in d["branches"]:
            lab = br["label"]
            kw = dict(color=_COLORS[lab], lw=1.8, label=lab) if lab in _COLORS else dict(color="0.7", lw=0.8)
            axs[0, c].plot(d["vstar"], br["g"], **kw)
            axs[1, c].plot(d["vstar"], br["f"], **kw)
        g_lh = np.concatenate([br["g"] for br in lh])
        g_lh = g_lh[np.isfinite(g_lh)]
        # resolve the neutral neighbourhoods: g clipped to [-0.1, 0.15], f* up to 1.6 x the L/H maximum
        axs[0, c].set_ylim(max(g_lh.min(), -0.1) * 1.2, min(max(g_lh.max(), 0.02), 0.15) * 1.2)
        axs[1, c].set_ylim(0.0, 1.6 * max(np.nanmax(br["f"]) for br in lh))
        for lab, p in rl["neutral"].items():
            big = lab == rl["controlling"]
            kw = dict(color=_COLORS[lab], mec="k", ms=13 if big else 8, mfc=_COLORS[lab] if big else "w", zorder=5)
            axs[0, c].plot(p["vstar"], 0.0, "*", **kw)
            axs[1, c].plot(p["vstar"], p["im"], "*", **kw)
        axs[0, c].axhline(0.0, color="k", lw=0.6)
        axs[0, c].set_ylabel("g = Re lam / |Im lam| [-]")
        axs[1, c].set_ylabel("f* = |Im lam| / omega0 [-]")
        axs[1, c].set_xlabel("V* = U / (b omega0) [-]")
        axs[0, c].set_title(_case_title(st), fontsize=9)
        for a in axs[:, c]:
            a.grid(alpha=0.3)
        axs[0, c].legend(fontsize=8)
    fig.suptitle("Fig. 10: V-g and V-f (Eq. 32)", fontsize=10)
    fig.tight_layout()
    return fig


def fig_shares(studies):
    """Fig. 11: participation (Eq. 33) and energy (Eq. 34) shares of the controlling roots."""
    fig, axs = subplots(1, 2, figsize=(11, 3.8))
    n = len(studies)
    width = 0.8 / n
    for i, st in enumerate(studies):
        d = shares_data(st)
        lab = f"phi = {st.card.configuration.fold_deg:g} deg ({d['label']})"
        for ax, key, groups in ((axs[0], "participation", GROUPS), (axs[1], "energy", GROUPS[:-1])):
            vals = [d[key].get(g, 0.0) for g in groups]
            ax.bar(np.arange(len(groups)) + (i - (n - 1) / 2) * width, vals, width, label=lab)
            ax.set_xticks(np.arange(len(groups)), groups)
    axs[0].set_ylabel("left-right participation p (Eq. 33)")
    axs[1].set_ylabel("structural energy share e (Eq. 34)")
    for ax in axs:
        ax.grid(alpha=0.3, axis="y")
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 11: shares of the controlling neutral roots", fontsize=10)
    fig.tight_layout()
    return fig


def _beam_quads(study, shape: AncestorShape, amp: float) -> list[np.ndarray]:
    sm = study.coupled.structure
    geo = sm.stations
    chord = study.card.components[0].chord
    r = geo.r0 + amp * shape.displacement
    ex = geo.R0[:, :, 0] + amp * np.cross(shape.rotation, geo.R0[:, :, 0])
    ex /= np.linalg.norm(ex, axis=1)[:, None]
    half = 0.5 * BEAM_WIDTH * chord * ex
    return [np.array([r[a] - half[a], r[b] - half[b], r[b] + half[b], r[a] + half[a]]) for _, a, b in shape.elements]


def fig_ancestors(study, shapes: Sequence[AncestorShape]):
    """Fig. 12: ancestor shapes as 3-D beams coloured by energy density, lattice wireframe."""
    from matplotlib import cm, colors
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    span = study.card.total_length
    fig = new_figure(figsize=(14.0, 4.2 * len(shapes)))
    grid = fig.add_gridspec(len(shapes), 2, width_ratios=(3.2, 1.0))
    norm = colors.Normalize(0.0, 1.0)
    cmap = cm.viridis
    for i, sh in enumerate(shapes):
        moved = np.concatenate([(c - np.asarray(c0)).reshape(-1, 3) for c, c0 in
                                zip(_surface(study, sh, 1.0), study.coupled.attached.lattice.corners)])
        amp = min(DISPLAY_FRACTION * span / max(np.abs(moved).max(), 1e-300),
                  DISPLAY_ROTATION / max(np.abs(sh.rotation).max(), 1e-300))
        dens = sh.density / sh.density.max()  # colour scale shared along the row (this ancestor)
        surf = _surface(study, sh, amp)
        pts = np.concatenate([c.reshape(-1, 3) for c in surf])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        pad = 0.05 * (hi - lo).max()
        lo, hi = lo - pad, hi + pad
        ax = fig.add_subplot(grid[i, 0], projection="3d")  # from behind and above
        quads = _beam_quads(study, sh, amp)
        ax.add_collection3d(Poly3DCollection(quads, facecolors=cmap(norm(dens)), edgecolors="k", linewidths=0.2))
        for c in surf:
            for j in range(c.shape[1]):
                ax.plot(c[:, j, 0], c[:, j, 1], c[:, j, 2], color="0.55", lw=0.3)
            for j in range(c.shape[0]):
                ax.plot(c[j, :, 0], c[j, :, 1], c[j, :, 2], color="0.55", lw=0.3)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo, zoom=1.35)  # equal scaling: twist and bending undistorted
        ax.view_init(elev=24, azim=-28)
        ax.set_xlabel("x [m]", fontsize=7)
        ax.set_ylabel("y [m]", fontsize=7)
        ax.set_zlabel("z [m]", fontsize=7)
        ax.tick_params(labelsize=6)
        top = max(sh.element_energy, key=sh.element_energy.get)
        ax.set_title(f"{sh.label} ancestor: f* = {sh.frequency_ratio:.4f} at V* = {sh.vstar:.2f}; "
                     f"largest strain energy in {top}; display x{amp:.3g} (IP not drawn)", fontsize=9)
        # view along the span: every section's chord line (surface) and beam element (colour);
        # twist shows as a fan of chord lines
        ax2 = fig.add_subplot(grid[i, 1])
        for c in surf:
            for j in range(c.shape[1]):
                ax2.plot(c[:, j, 0], c[:, j, 2], color="0.6", lw=0.5)
        for quad, d in zip(quads, dens):
            ax2.plot([quad[0][0], quad[3][0]], [quad[0][2], quad[3][2]], color=cmap(norm(d)), lw=2.0)
        ax2.set_aspect("equal", adjustable="datalim")
        ax2.set_xlabel("x [m]", fontsize=7)
        ax2.set_ylabel("z [m]", fontsize=7)
        ax2.tick_params(labelsize=6)
        ax2.set_title("view along the span (chord lines)", fontsize=8)
        ax2.grid(alpha=0.3)
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.subplots_adjust(left=0.0, right=0.97, top=0.93, bottom=0.12, hspace=0.15, wspace=0.05)
    cax = fig.add_axes([0.3, 0.05, 0.4, 0.015])
    fig.colorbar(sm, cax=cax, orientation="horizontal", label="strain-energy density / panel max [-]")
    c = study.card.configuration
    fig.suptitle(f"Fig. 12: low-speed ancestors at eps_A = {c.offset:g}, phi = {c.fold_deg:g} deg", fontsize=10)
    return fig


# ----------------------------------------------------------------------------
# driver
# ----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class BranchFigures:
    """Result of :func:`branch_figures`: the studies, the valley index, ancestor shapes, written paths."""

    studies: tuple
    valley: int
    ancestors: tuple
    paths: tuple

    def to_dict(self) -> dict:
        cases = []
        for st in self.studies:
            conf = st.card.configuration
            cases.append({"offset": conf.offset, "fold_deg": conf.fold_deg,
                          "flutter_speed_vstar": st.flutter_speed_vstar,
                          "flutter_frequency_ratio": st.flutter_frequency_ratio,
                          "controlling_branch": st.controlling_label,
                          "root_locus": root_locus_data(st), "vg_vf": vg_vf_data(st), "shares": shares_data(st)})
        anc = [{"label": a.label, "vstar": a.vstar, "frequency_ratio": a.frequency_ratio,
                "q": {"labels": list(self.studies[self.valley].coupled.structure.labels),
                      "re": a.q.real, "im": a.q.imag},
                "element_energy_density": a.density, "elements": [list(e) for e in a.elements],
                "element_energy": a.element_energy, "block_energy": a.block_energy,
                "station_displacement": a.displacement, "station_rotation": a.rotation} for a in self.ancestors]
        return {"cases": cases, "valley_fold_deg": self.studies[self.valley].card.configuration.fold_deg,
                "ancestors": anc,
                "energy_density": "bending-torsion only: 1/2 (EI_out k_x^2 + GJ k_y^2 + EI_in k_z^2), "
                                  "kappa = R0^T (theta_b - theta_a) / h"}


def branch_figures(card: Card, out_dir: str | Path, *, offset: float = DEFAULT_OFFSET,
                   folds_deg: Sequence[float] = DEFAULT_FOLDS_DEG, valley_fold_deg: float | None = None,
                   speed_count: int | None = None) -> BranchFigures:
    """Compute and write Figs. 9-12 (PNG) and ``branch_figures.json`` into `out_dir` (atomic writes).

    The valley configuration of Fig. 12 is `valley_fold_deg` (one of `folds_deg`), else the
    first L-controlled fold angle, else the middle one.
    """
    studies = branch_cases(card, offset, folds_deg, speed_count)
    folds = [st.card.configuration.fold_deg for st in studies]
    if valley_fold_deg is not None:
        hits = [i for i, f in enumerate(folds) if math.isclose(f, valley_fold_deg, abs_tol=1e-9)]
        if not hits:
            raise InputError(f"valley_fold_deg: {valley_fold_deg:g} is not one of the fold angles {folds}")
        valley = hits[0]
    else:
        ls = [i for i, st in enumerate(studies) if st.controlling_label == "L"]
        valley = ls[0] if ls else len(studies) // 2
    vs = studies[valley]
    labels = [lab for lab in ("L", "H") if lab in _lh(vs)]
    ancestors = tuple(ancestor_shape(vs, lab) for lab in labels)
    out = Path(out_dir)
    paths = []
    for name, fig in (("fig9_root_loci.png", fig_root_loci(studies)), ("fig10_vg_vf.png", fig_vg_vf(studies)),
                      ("fig11_shares.png", fig_shares(studies)), ("fig12_ancestors.png", fig_ancestors(vs, ancestors))):
        paths.append(io.save_figure(fig, out / name, dpi=130))
    res = BranchFigures(studies=tuple(studies), valley=valley, ancestors=ancestors, paths=())
    paths.append(io.write_json(out / "branch_figures.json", res.to_dict()))
    return BranchFigures(studies=tuple(studies), valley=valley, ancestors=ancestors, paths=tuple(paths))


# ----------------------------------------------------------------------------
# zfold reproduce stage
# ----------------------------------------------------------------------------
PAPER_SEQUENCE = ((6.25, "H", 0.295277), (12.5, "L", 0.147218), (13.125, "H", 0.293424))  # Sec. IV B
PAPER_HINGE_SHARE_MAX = 0.013  # Sec. IV C: individual hinge-energy shares <= 1.3 %


def _switches(previous: Mapping) -> list | None:
    for res in previous.values():
        if isinstance(res, Mapping) and isinstance(res.get("switches"), list):
            return res["switches"]
    return None


def stage_branches(card_path, out_dir, previous, *, offset: float = DEFAULT_OFFSET):
    """``zfold reproduce`` stage: Figs. 9-12 into OUT/branches at fold angles around the switches of
    the offset slice found by an earlier stage (any previous result with a ``switches`` list, i.e.
    ``flutter_map.json``), else the paper's angles; Markdown compares with Sec. IV B-C."""
    from zfold_mbs.card import load_card
    from zfold_mbs.report import StageOutput

    sw = _switches(previous)
    try:
        folds = folds_around_switches(sw, offset) if sw else DEFAULT_FOLDS_DEG
        source = f"around the switches of the {offset:g} slice" if sw else "the paper's (no map switches)"
    except InputError:
        folds, source = DEFAULT_FOLDS_DEG, f"the paper's (the map has no switch on the {offset:g} slice)"
    res = branch_figures(load_card(card_path), Path(out_dir) / "branches", offset=offset, folds_deg=folds)
    doc = res.to_dict()
    rows = []
    for st in res.studies:
        sh = shares_data(st)
        hinge = max(v for g, v in sh["energy"].items() if g.startswith("J"))
        rows.append(f"| {st.card.configuration.fold_deg:.4g} | {sh['label']} | {sh['vstar']:.4f} | "
                    f"{sh['frequency_ratio']:.4f} | {sh['energy'].get('B1', 0):.3f} | "
                    f"{sh['energy'].get('B2', 0):.3f} | {100 * hinge:.2f} |")
    ours = "-".join(st.controlling_label for st in res.studies)
    paper = "-".join(lab for _, lab, _ in PAPER_SEQUENCE)
    md = (f"Offset {offset:g}, fold angles {source}: controlling sequence **{ours}** (paper {paper} at "
          + ", ".join(f"{f:g} deg ({lab}, f* = {w:.4f})" for f, lab, w in PAPER_SEQUENCE) + ").\n\n"
          "| fold [deg] | controlling | V_f* | f* | energy B1 | energy B2 | max hinge energy [%] |\n"
          "|---|---|---|---|---|---|---|\n" + "\n".join(rows)
          + f"\n\nPaper: hinge-energy shares <= {100 * PAPER_HINGE_SHARE_MAX:.1f} %; the L-controlled root "
          "concentrates energy in B1, the H-controlled ones distribute more through B2. Fig. 12 shows the "
          f"ancestors at phi = {doc['valley_fold_deg']:g} deg. Numbers: `branches/branch_figures.json`.\n\n"
          + "\n".join(f"![{p.stem}](branches/{p.name})" for p in res.paths if p.suffix == ".png") + "\n")
    figs = tuple(f"branches/{p.name}" for p in res.paths if p.suffix == ".png")
    return StageOutput(doc, md, figs)
