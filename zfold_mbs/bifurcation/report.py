"""The double-Hopf stage of `zfold reproduce`: ours beside the paper (Sec. V A, V C, Table 4, Figs. 13, 15).

Runs :func:`zfold_mbs.bifurcation.study.double_hopf_study` on the card (the
11-coordinate family basis of the paper) and, as a model-form check, on the
same card with three structural vectors per family; writes
``double_hopf/double_hopf.json``, the figures, and a markdown section.
"""
from __future__ import annotations

import math
from pathlib import Path

from zfold_mbs.bifurcation.pairs import DoubleHopfError
from zfold_mbs.bifurcation.study import PAPER, DoubleHopfStudy, double_hopf_study, with_vectors_per_family
from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError

__all__ = ["stage_double_hopf", "markdown"]


def _fmt(x, spec=".4g"):
    return "n/a" if x is None else format(x, spec)


def _variant_lines(variant: DoubleHopfStudy | None, variant_note: str) -> list[str]:
    """The model-form paragraph: the same study with three structural vectors per family."""
    lines = ["\nModel form: the same study with three structural vectors per family "
             "(29 coordinates instead of the paper's 11):\n"]
    if variant is not None:
        for r in variant.curve_folds([-0.35, -0.25, -0.15]):
            lines.append(f"- offset {r['offset']:+.2f}: low-angle curve at {_fmt(r['low_fold_deg'], '.2f')} deg, "
                         f"high-angle curve at {_fmt(r['high_fold_deg'], '.2f')} deg")
    if variant is not None and variant.point is not None:
        q = variant.point
        lines.append(f"- 1:2 point ({q.offset:+.4f}, {q.fold_deg:.3f} deg, V* {q.vstar:.4f}), frequencies "
                     f"({q.frequency_ratio('L'):.4f}, {q.frequency_ratio('H'):.4f}) omega_0.")
    elif variant is not None:
        lines.append("- no 1:2 point on its high-angle curve inside the offset domain.")
    if variant_note:
        lines.append(f"- {variant_note}")
    return lines


def markdown(study: DoubleHopfStudy) -> str:
    """The report section (tables ours beside the paper); the model-form check has its own (:func:`stage_model_form`)."""
    lines = []
    p = study.point
    rows = study.curve_folds([-0.35, -0.30, -0.25, -0.20, -0.15, -0.10])
    lines.append("Simultaneous-neutrality curves beta_L = beta_H = 0 (Eq. 38, Fig. 13a), continued on a chain of "
                 "local common-coordinate charts (Eq. 35-37); fold angle [deg] and V* at each map offset (the "
                 "flutter map's H->L and L->H switches lie on them, `tests/zfold_mbs/bifurcation`):\n")
    lines.append("| offset | low-angle fold | V* | high-angle fold | V* |\n|---|---|---|---|---|")
    for r in rows:
        lines.append(f"| {r['offset']:+.2f} | {_fmt(r['low_fold_deg'], '.3f')} | {_fmt(r['low_vstar'], '.4f')} | "
                     f"{_fmt(r['high_fold_deg'], '.3f')} | {_fmt(r['high_vstar'], '.4f')} |")
    X = study.low.x if study.low.points else None
    if X is not None:
        k = X[:, 0].argmax()
        lines.append(f"\nThe two curves join at a turning point in offset, eps_A = {X[k, 0]:+.4f} "
                     f"(fold {math.degrees(X[k, 1]):.2f} deg): for larger offsets there is no L valley.\n")
    if p is None:
        lines.append("**No 1:2 point (Delta_12 = 0) on the high-angle curve inside the offset domain.**")
        return "\n".join(lines)
    cr = study.chart_residuals
    w0 = p.omega0
    lines.append("1:2 resonant point (Eq. 39, Table 4): Newton on (beta_L, beta_H, Delta_12) = 0 in the chart, "
                 "re-evaluated in the direct coupled descriptor (the Table 4 residuals), then polished in the "
                 "direct descriptor:\n")
    lines.append("| quantity | ours | paper |\n|---|---|---|")
    lines.append(f"| (eps_A, phi, V*) | ({p.offset:+.4f}, {p.fold_deg:.3f} deg, {p.vstar:.4f}) | "
                 f"({PAPER['offset']:+.4f}, {PAPER['fold_deg']:.2f} deg, {PAPER['vstar']:.3f}) |")
    lines.append(f"| U* [m/s] | {p.speed:.4f} | {PAPER['speed_m_s']:.3f} |")
    lines.append(f"| (omega_L, omega_H) [rad/s] | ({p.eigenvalues['L'].imag:.4f}, {p.eigenvalues['H'].imag:.4f}) | "
                 f"({PAPER['omega_L_rad_s']:.3f}, {PAPER['omega_H_rad_s']:.3f}) |")
    lines.append(f"| normalized frequencies | ({p.frequency_ratio('L'):.4f}, {p.frequency_ratio('H'):.4f}) | "
                 f"({PAPER['frequency_ratio_L']:.4f}, {PAPER['frequency_ratio_H']:.4f}) |")
    lines.append(f"| chart solution re-evaluated: (beta_L, beta_H) [1/s] | ({cr[0] * w0:.3g}, {cr[1] * w0:.3g}) | "
                 f"({PAPER['beta_L_per_s']:.3g}, {PAPER['beta_H_per_s']:.3g}) |")
    lines.append(f"| chart solution re-evaluated: Delta_12 | {cr[2]:.3g} | {PAPER['detuning']:.3g} |")
    lines.append(f"| polished point: max abs(F) (units of omega_0) | {abs(p.conditions).max():.2g} | - |")
    lines.append(f"| both pairs simple: min distance to the rest / omega_0 | {p.separation:.4f} | yes |")
    lines.append(f"| largest real part of the remaining spectrum / omega_0 | {p.spectral_gap:.4f} | separated |")
    u = study.unfolding
    lines.append("\nLocal chart and unfolding (Eq. 36-37, 45, Fig. 15):\n")
    lines.append("| quantity | ours | paper |\n|---|---|---|")
    lines.append(f"| chart L/H eigenvalue error at 8 off-sample points (relative) | "
                 f"{study.chart_check.max_relative:.2e} | - |")
    lines.append(f"| Eq. (37) actions vs central differences of the direct descriptor | {study.actions_error:.2e} | - |")
    lines.append(f"| raw singular values | {', '.join(f'{x:.4g}' for x in u.raw)} | "
                 f"{', '.join(f'{x:g}' for x in PAPER['singular_values_raw'])} |")
    lines.append(f"| scaled singular values | {', '.join(f'{x:.4g}' for x in u.scaled)} | "
                 f"{', '.join(f'{x:g}' for x in PAPER['singular_values_scaled'])} |")
    lines.append(f"| scaled condition number | {u.condition_scaled:.0f} | ~{PAPER['condition_scaled']:.0f} |")
    lines.append("\nUnits of J_U here: rows beta/omega_0, beta/omega_0, Delta_12; columns eps_A, phi [rad], V*; box "
                 "half-widths (0.05, 2.5 deg, 0.05). The paper states neither its raw units nor its V* width, so "
                 "only the shape of the scaled spectrum (full rank, strong anisotropy) compares.")
    return "\n".join(lines)


def stage_double_hopf(card_path: Path, out_dir: Path, previous: dict):
    """Curves, 1:2 point, chart check and unfolding (Sec. V A, V C) of the card's model."""
    from zfold_mbs import io
    from zfold_mbs.report import StageOutput
    from zfold_mbs.bifurcation.figures import write_figures

    study = double_hopf_study(load_card(card_path))
    sub = out_dir / "double_hopf"
    doc = study.to_dict()
    io.write_json(sub / "double_hopf.json", doc)
    figs = tuple(f"double_hopf/{p.name}" for p in write_figures(study, sub))
    md = (markdown(study) + "\n\n" + "\n".join(f"![{Path(f).stem}]({f})" for f in figs) + "\n")
    return StageOutput(doc, md, figs)


def stage_model_form(card_path: Path, out_dir: Path, previous: dict):
    """Model-form check of the double-Hopf study: three structural vectors per family (Sec. V A).

    A stage of its own (it does not read the card study's results), so that a concurrent
    ``zfold reproduce`` runs it beside the others.
    """
    from zfold_mbs import io
    from zfold_mbs.report import StageOutput

    card = load_card(card_path)
    try:
        variant = double_hopf_study(with_vectors_per_family(card, 3), seed_folds_deg=tuple(range(0, 65, 5)))
        doc, note = variant.to_dict(), ""
    except (InputError, DoubleHopfError) as exc:
        variant, note = None, f"no double-Hopf study with three vectors per family: {str(exc).splitlines()[0]}"
        doc = {"error": note}
    io.write_json(out_dir / "double_hopf" / "model_form_3_vectors.json", doc)
    return StageOutput({"variant_3_vectors": doc}, "\n".join(_variant_lines(variant, note)).strip() + "\n")
