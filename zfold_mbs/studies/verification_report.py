"""Figures (like paper Figs. 3-7), Table 3 and files of a :class:`~zfold_mbs.studies.verification.Verification`.

``write_verification(ver, out_dir)`` writes, atomically (``zfold_mbs.io``):

* ``verification.json``  -- ``Verification.to_dict()`` (all values and errors);
* ``verification.md``    -- Table 3 with the paper's numbers beside ours, one
  table per sequence, timings;
* ``fig3_structure.png``, ``fig4_wake_length.png``, ``fig5_wake_spacing.png``
  (spatial sequences: values and Eq. 25 errors), ``fig6_structural_rom.png``,
  ``fig7_wake_rom.png`` (Eq. 25 and Eq. 29 errors against the ROM reference).

Errors are drawn on log axes; the reference itself (error exactly 0) is not
drawn on them and is marked by a dotted vertical line.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from zfold_mbs import io
from zfold_mbs.studies.verification import Verification
from zfold_mbs.figures import subplots

__all__ = ["table3_markdown", "verification_markdown", "verification_figures", "write_verification"]

_SEQ = {
    "structure": ("fig3_structure.png", "N_e = N_v per component", "Fig. 3: aligned structural-grid refinement"),
    "wake_length": ("fig4_wake_length.png", "L_w / c", "Fig. 4: wake-length refinement"),
    "wake_spacing": ("fig5_wake_spacing.png", "dx_w / c", "Fig. 5: wake-spacing refinement"),
}
_ROM = {
    "structural": ("fig6_structural_rom.png", "r_s", "Fig. 6: structural ROM convergence"),
    "wake": ("fig7_wake_rom.png", "r_w", "Fig. 7: wake ROM convergence"),
}



def _fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, (tuple, list)):
        return f"{_fmt(x[0], digits)} to {_fmt(x[1], digits)}"
    return f"{x:.{digits}g}" if x != 0 else "0"


def table3_markdown(ver: Verification) -> str:
    """Table 3 as Markdown: ours | paper for speed, frequency and FRF errors [%]."""
    lines = ["| Comparison | V_f* error [%] ours | paper | omega_f error [%] ours | paper "
             "| FRF error [%] ours | paper |",
             "|---|---|---|---|---|---|---|"]
    for row in ver.table3():
        o, p = row["ours"] or {}, row["paper"]
        lines.append(f"| {row['comparison']} | {_fmt(o.get('speed'))} | {_fmt(p['speed'])} | "
                     f"{_fmt(o.get('frequency'))} | {_fmt(p['frequency'])} | {_fmt(o.get('frf'))} | "
                     f"{_fmt(p['frf'])} |")
    return "\n".join(lines)


def verification_markdown(ver: Verification, figures: list[str] | None = None) -> str:
    """The ``verification.md`` report."""
    p, ref = ver.plan, ver.reference
    r = p.reference
    out = [f"# Verification of {ver.card_name}{' (quick subset)' if p.is_quick else ''}", "",
           f"Spatial refinement at (eps_A, phi) = ({p.offset:g}, {p.fold_deg:g} deg) against the common "
           f"reference N_e = N_v = {r.n_elements}, L_w/c = {r.wake_length:g}, dx_w/c = {r.wake_spacing:g} "
           f"(N_w = {r.wake_rows}): V_f* = {ref.vstar:.6f}, omega_f/omega0 = {ref.frequency_ratio:.6f}, "
           f"controlling branch {ref.label}.", "",
           f"Every spatial value is a full-order-wake neutral point refined from a balanced r_w = "
           f"{p.spatial_wake_order} tracking model; the reduced value is listed beside it. "
           "Wake length L_w/c = N_w dx_w/c: the transported rows of aero.linear (Table 2 convention).", "",
           "## Table 3", "", table3_markdown(ver), ""]
    for seq, (_, xlabel, title) in _SEQ.items():
        out += [f"## {title}", "", f"| {xlabel} | N_w | V_f* | omega_f/omega0 | branch | e_V [%] | e_omega [%] "
                "| V_f* (r_w model) |", "|---|---|---|---|---|---|---|---|"]
        for e in ver.sequence(seq):
            v = e.value
            out.append(f"| {e.parameter:.4g} | {e.grid.wake_rows} | {v.vstar:.6f} | {v.frequency_ratio:.6f} | "
                       f"{v.label} | {e.e_speed:.4g} | {e.e_frequency:.4g} | {v.reduced_vstar:.6f} |")
        out.append("")
    out += ["## ROM convergence (Eq. 28, 29)", "",
            f"On the card's grid; reference (r_s, r_w) = {tuple(p.rom_reference)}. FRF error: generalized "
            "transfer q -> Q_a including direct and pressure-rate terms, k = 0.01..2 (60 log points, "
            "trapezoidal in ln k), ports scaled by M_s,ii^-1/2; truncated structures are compared on their "
            "retained ports.", "",
            "| point | sequence | r_s | r_w | V_f* | omega_f/omega0 | branch | e_V [%] | e_omega [%] | e_G [%] |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for e in ver.rom:
        v = e.value
        out.append(f"| {e.point} | {e.sequence} | {e.r_s} | {e.r_w} | {v.vstar:.5f} | {v.frequency_ratio:.5f} | "
                   f"{v.label} | {e.e_speed:.4g} | {e.e_frequency:.4g} | {e.e_frf:.4g} |")
    t = ver.timings_s
    out += ["", f"Wall time: spatial {t['spatial']:.1f} s, ROM {t['rom']:.1f} s, total {t['total']:.1f} s.", ""]
    if figures:
        out += ["## Figures", ""] + [f"![{Path(f).stem}]({Path(f).name})" for f in figures] + [""]
    return "\n".join(out)


def _log_errors(ax, x, ys, labels, markers):
    for y, lab, m in zip(ys, labels, markers):
        y = np.asarray(y, dtype=float)
        ok = y > 0
        ax.semilogy(np.asarray(x)[ok], y[ok], m, label=lab)


def _spatial_figure(ver: Verification, seq: str):
    _, xlabel, title = _SEQ[seq]
    es = ver.sequence(seq)
    x = np.array([e.parameter for e in es])
    fig, axs = subplots(1, 3, figsize=(12, 3.6))
    ref = ver.reference
    axs[0].plot(x, [e.value.vstar for e in es], "o-")
    axs[0].axhline(ref.vstar, color="0.5", ls=":")
    axs[0].set_ylabel("V_f* [-]")
    axs[1].plot(x, [e.value.frequency_ratio for e in es], "s-", color="C1")
    axs[1].axhline(ref.frequency_ratio, color="0.5", ls=":")
    axs[1].set_ylabel("omega_f / omega0 [-]")
    _log_errors(axs[2], x, [[e.e_speed for e in es], [e.e_frequency for e in es]],
                ["e_V (Eq. 25)", "e_omega (Eq. 25)"], ["o-", "s-"])
    # the paper's Table 3 errors at the baseline grid, where it lies inside the sequence
    from zfold_mbs.studies.verification import PAPER

    base, key = {"structure": (8.0, "structure_8"), "wake_length": (7.2, "wake_length_7.2"),
                 "wake_spacing": (0.30, "wake_spacing_0.30")}[seq]
    if x.min() - 1e-9 <= base <= x.max() + 1e-9:
        axs[2].semilogy([base], [PAPER[key]["speed"]], "x", color="C0", ms=9, label="paper e_V (Table 3)")
        axs[2].semilogy([base], [PAPER[key]["frequency"]], "+", color="C1", ms=11, label="paper e_omega (Table 3)")
    axs[2].set_ylabel("error vs common reference [%]")
    axs[2].legend(fontsize=7)
    xr = {"structure": ver.plan.reference.n_elements, "wake_length": ver.plan.reference.wake_length,
          "wake_spacing": ver.plan.reference.wake_spacing}[seq]
    for ax in axs:
        ax.set_xlabel(xlabel)
        ax.axvline(xr, color="0.7", ls=":", lw=0.8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title} ({ver.card_name}, eps_A = {ver.plan.offset:g}, phi = {ver.plan.fold_deg:g} deg)",
                 fontsize=10)
    fig.tight_layout()
    return fig


def _rom_figure(ver: Verification, seq: str):
    _, xlabel, title = _ROM[seq]
    fig, axs = subplots(1, 3, figsize=(12, 3.6))
    what = (("e_speed", "critical-speed error [%]"), ("e_frequency", "critical-frequency error [%]"),
            ("e_frf", "total FRF error, Eq. (29) [%]"))
    for k, point in enumerate(ver.plan.rom_points):
        es = ver.rom_sequence(point, seq)
        x = [e.r_s if seq == "structural" else e.r_w for e in es]
        for ax, (attr, _) in zip(axs, what):
            _log_errors(ax, x, [[getattr(e, attr) for e in es]], [point], [f"{'osd'[k % 3]}-"])
    for ax, (_, ylabel) in zip(axs, what):
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    rs, rw = ver.plan.rom_reference
    fig.suptitle(f"{title} ({ver.card_name}; reference (r_s, r_w) = ({rs}, {rw}))", fontsize=10)
    fig.tight_layout()
    return fig


def verification_figures(ver: Verification) -> dict[str, object]:
    """File name -> matplotlib figure for Figs. 3-7."""
    figs = {name: _spatial_figure(ver, seq) for seq, (name, _, _) in _SEQ.items()}
    figs.update({name: _rom_figure(ver, seq) for seq, (name, _, _) in _ROM.items()})
    return figs


def write_verification(ver: Verification, out_dir: str | Path) -> list[Path]:
    """Write JSON, Markdown and Figs. 3-7 into `out_dir` (atomic writes); returns the paths."""
    out = Path(out_dir)
    paths = []
    for name, fig in verification_figures(ver).items():
        paths.append(io.save_figure(fig, out / name, dpi=130))
    paths.append(io.write_json(out / "verification.json", ver.to_dict()))
    paths.append(io.write_text(out / "verification.md", verification_markdown(ver, [p.name for p in paths])))
    return paths


def stage_verification(card_path, out_dir, previous, *, quick: bool = False):
    """``zfold reproduce`` stage: run the verification, write its files into OUT/verification,
    return a ``zfold_mbs.report.StageOutput`` (results: the JSON document; Markdown: Table 3
    beside the paper's and Figs. 3-7)."""
    from zfold_mbs.card import load_card
    from zfold_mbs.report import StageOutput
    from zfold_mbs.studies.verification import VerificationPlan, run_verification

    ver = run_verification(load_card(card_path), VerificationPlan.quick() if quick else VerificationPlan.paper())
    sub = Path(out_dir) / "verification"
    paths = write_verification(ver, sub)
    figs = tuple(f"verification/{p.name}" for p in paths if p.suffix == ".png")
    r = ver.reference
    md = (f"Common spatial reference (Eq. 24) at (eps_A, phi) = ({ver.plan.offset:g}, {ver.plan.fold_deg:g} deg): "
          f"V_f* = {r.vstar:.5f}, omega_f/omega0 = {r.frequency_ratio:.5f} ({r.label} controls); full-order wake "
          f"at every grid. Wall time {ver.timings_s['total']:.0f} s. Details: `verification/verification.md`.\n\n"
          "**Table 3** (ours beside the paper's):\n\n" + table3_markdown(ver) + "\n\n"
          + "\n".join(f"![{Path(f).stem}]({f})" for f in figs) + "\n")
    return StageOutput(ver.to_dict(), md, figs)
