"""`zfold reproduce`: the paper's studies end to end from the baseline card.

Each stage is a function ``(card_path, out_dir, previous) -> StageOutput``
run by ``zfold_mbs.app.pipeline.run_study`` (cached by card content and code
version, atomic outputs). The report (``report.md``) puts, for every paper
figure or table, what we got beside what the paper reports.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from zfold_mbs.card import load_card
from zfold_mbs.cards import find_card
from zfold_mbs.app.pipeline import Stage, StageOutput

__all__ = [
    "default_card",
    "stage_structure",
    "SHARPY_GOLAND",
    "stage_goland",
    "PAPER_VALLEY",
    "stage_flutter_map",
    "stages",
]

GOLAND_CARD = find_card("goland")  # shipped card (zfold_mbs.cards); read by the goland stage (part of its cache key)


def default_card() -> Path:
    """The calibrated Z-fold baseline card shipped with the package (``models/``, zfold_mbs.cards)."""
    return find_card("zfold_baseline")


def stage_structure(card_path: Path, out_dir: Path, previous: dict) -> StageOutput:
    """Full-order vs 11-coordinate frequencies at folds 0, 30, 60 deg (Eq. 23, 27)."""
    from zfold_mbs.structure.basis import structural_model

    card = load_card(card_path)
    rows, res = [], {}
    for fold in (0.0, 30.0, 60.0):
        sm = structural_model(card.with_configuration(fold_deg=fold))
        full = np.asarray(sm.full.frequencies_hz[:6])
        red = np.asarray(sm.frequencies_hz[:6])
        res[f"{fold:g}"] = {"full_order_hz": full, "reduced_hz": red, "labels": list(sm.mode_labels[:6])}
        for i, (f, r, lab) in enumerate(zip(full, red, sm.mode_labels)):
            rows.append(f"| {fold:g} | {i + 1} | {f:.4f} | {r:.4f} | {100 * (r / f - 1):+.2f} | {lab} |")
    md = ("Natural frequencies of the Exudyn model (full order) and of the reduced basis "
          "q = (IP, B, T per component, theta12, theta23), offset from the card. The basis keeps one "
          "vector per family, so modes without a family of their own (the chain's higher bending) "
          "are stiffer in the reduced model; the flutter branches live in the lowest modes.\n\n"
          "| fold [deg] | mode | full [Hz] | reduced [Hz] | error [%] | dominant |\n|---|---|---|---|---|---|\n"
          + "\n".join(rows))
    return StageOutput(res, md)


SHARPY_GOLAND = (166.0, 69.3)  # docs/references.md Sec. 4: SHARPy linear UVLM, 16 x 16 per side, 10-chord wake


def stage_goland(card_path: Path, out_dir: Path, previous: dict) -> StageOutput:
    """Goland wing flutter (the classical benchmark), reduced and full-order wake, vs SHARPy."""
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.accurate import crossing_limit_hz
    from zfold_mbs.flutter.study import flutter_study
    from zfold_mbs.structure.accuracy import structure_record

    card = load_card(GOLAND_CARD)
    cm = coupled_model(card)
    rows, res = [], {}
    for name, full in (("reduced", False), ("full_order", True)):
        st = flutter_study(card, full_order=full, coupled=cm)
        rec = structure_record(cm.structure, card.reduction.structural_basis, crossing_limit_hz(st))
        res[name] = {"flutter_speed_m_s": st.flutter_speed, "flutter_frequency_rad_s": st.flutter_frequency,
                     "structure": rec.to_dict()}
        rows.append(f"| {name.replace('_', ' ')} ({cm.primitives(full).n_w} wake states) | "
                    f"{st.flutter_speed:.2f} | {100 * (st.flutter_speed / SHARPY_GOLAND[0] - 1):+.2f} | "
                    f"{st.flutter_frequency:.2f} | {100 * (st.flutter_frequency / SHARPY_GOLAND[1] - 1):+.2f} |")
    md = ("`models/goland.toml` (docs/references.md Sec. 4: 16 x 16 panels per side, mirrored, wake 10 chords "
          "at panel-length spacing). SHARPy's linear UVLM gives 166 m/s and about 69.3 rad/s; strip theory "
          "137 m/s.\n\n| model | V_f [m/s] | vs SHARPy [%] | omega_f [rad/s] | vs SHARPy [%] |\n|---|---|---|---|---|\n"
          + "\n".join(rows))
    return StageOutput(res, md)


PAPER_VALLEY = {"vstar": 1.943, "f_L": 0.147218, "f_H": (0.295277, 0.293424), "hinge_share_max": 0.013,
                "switches_deg": (6.25, 12.5, 13.125)}


def stage_flutter_map(card_path: Path, out_dir: Path, previous: dict) -> StageOutput:
    """The 78-point flutter map (Sec. IV A, Figs. 8, G1, G2) and the calibration targets (i)-(iii)."""
    from zfold_mbs import io
    from zfold_mbs.studies.flutter_map import MapGrid, flutter_map
    from zfold_mbs.studies.map_figures import write_figures

    card = load_card(card_path)
    fmap = flutter_map(card, MapGrid.paper(), workers=2, progress=False)
    sub = out_dir / "flutter_map"
    from zfold_mbs.flutter.resolution import map_resolution

    doc = {**fmap.to_dict(), "crossing_resolution": map_resolution(fmap, card)}
    io.write_json(sub / "flutter_map.json", doc)
    io.write_text(sub / "flutter_map.csv", fmap.to_csv())
    figs = [f"flutter_map/{p.name}" for p in write_figures(fmap, sub, card.model.name)]
    pts = fmap.points
    finite = sum(p.flutter_speed_vstar is not None for p in pts)
    sl = fmap.slice(-0.25)
    seq = " ".join(f"{p.fold_deg:g}:{p.controlling_branch}" for p in sl)
    sw = [s for s in fmap.switches if abs(s.offset + 0.25) < 1e-9]
    valley = [p for p in sl if p.controlling_branch == "L" and p.fold_deg <= 30]
    hinge = max((p.hinge_share for p in pts if p.hinge_share is not None), default=float("nan"))
    lines = [f"- (i) finite flutter speed at **{finite} of {len(pts)}** map points (paper: 78 of 78).",
             f"- (ii) controlling branch on the -0.25 slice: {seq}.",
             "  Switches: " + (", ".join(f"{s.from_}->{s.to} at {s.fold_deg:.2f} deg" for s in sw) or "none")
             + " (paper: H at 6.25, L at 12.5, H at 13.125 deg)."]
    if valley:
        v = valley[0]
        lines.append(f"- (iii) valley point {v.fold_deg:g} deg: V_f* = {v.flutter_speed_vstar:.3f} (paper 1.943, "
                     f"{100 * (v.flutter_speed_vstar / 1.943 - 1):+.1f} %), f_L = {v.flutter_frequency_ratio:.3f} "
                     f"omega_0 (paper 0.147).")
    hs = [p.flutter_frequency_ratio for p in sl if p.controlling_branch == "H" and p.fold_deg <= 20]
    if hs:
        lines.append(f"- H-controlled frequencies on the slice up to 20 deg: {min(hs):.3f}-{max(hs):.3f} omega_0 "
                     "(paper 0.295, 0.293).")
    lines.append(f"- largest hinge energy share of a controlling root over the map: {100 * hinge:.2f} % "
                 "(paper <= 1.3 %).")
    lines.append("- model form: like the paper, the map uses the 11-coordinate family basis (Eq. 23, 27). With "
                 "every structural degree of freedom kept (`zfold flutter CARD --structure full`) the L branch "
                 "goes unstable 8-25 % earlier on this slice and the sequence at 5/10/15 deg becomes H-L-L "
                 "(docs/structure-basis.md): the calibrated phenomena belong to the reduced model.")
    md = ("Baseline grid, reduced model (r_s = 9, r_w from the card), L/H continued by ancestor overlap "
          "(docs/flutter-map.md). Data: `flutter_map/flutter_map.json`, `flutter_map/flutter_map.csv`.\n\n"
          + "\n".join(lines) + "\n\n" + "\n".join(f"![{Path(f).stem}]({f})" for f in figs) + "\n")
    return StageOutput(doc, md, tuple(figs))


def stages() -> list[Stage]:
    """The stages of `zfold reproduce`, in report order.

    ``needs`` says which stages read another's results (only the branch figures read the map's
    switches); ``cost`` is the serial run time measured on the baseline card [s] (2026-12-17,
    idle 2-core machine), the order hint of a concurrent run.
    """
    from zfold_mbs.studies.branch_figures import stage_branches
    from zfold_mbs.studies.verification_report import stage_verification
    from zfold_mbs.bifurcation.report import stage_double_hopf, stage_model_form
    from zfold_mbs.nonlinear.report import stage_normal_form
    from zfold_mbs.nonlinear.orbit_report import stage_orbits

    return [
        Stage("structure", "Structure: natural frequencies (Sec. III A)", stage_structure, needs=(), cost=0.1),
        Stage("goland", "Goland wing flutter vs SHARPy (docs/references.md Sec. 4)", stage_goland,
              inputs=(GOLAND_CARD,), needs=(), cost=2),
        Stage("flutter_map", "Flutter map and calibration targets (Sec. IV A, Figs. 8, G1, G2)", stage_flutter_map,
              needs=(), cost=28),
        Stage("branches", "High-low-high sequence: root loci, V-g/V-f, shares, ancestors (Sec. IV B-C, Figs. 9-12)",
              stage_branches, needs=("flutter_map",), cost=2),
        Stage("verification", "Spatial and reduced-order verification (Sec. III, Table 3, Figs. 3-7)",
              stage_verification, needs=(), cost=24),
        Stage("double_hopf", "Double-Hopf localization: curves, 1:2 point, unfolding (Sec. V A, V C, Table 4, "
              "Figs. 13, 15)", stage_double_hopf, needs=(), cost=14),
        Stage("model_form", "Double-Hopf model-form check: three structural vectors per family (Sec. V A)",
              stage_model_form, needs=(), cost=35),
        Stage("normal_form", "1:2 normal form, quotient and reconstruction (Sec. V B-VI A, Tables 5-6, Figs. 14, 16-19)",
              stage_normal_form, needs=(), cost=9),
        Stage("orbits", "Periodic orbits, Floquet multipliers, cubic hinge (Sec. VI B, VII, Table 7, Figs. 20-22)",
              stage_orbits, needs=(), cost=22),
    ]
