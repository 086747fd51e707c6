"""`zfold reproduce`: the paper's studies end to end from the baseline card.

Each stage is a function ``(card_path, out_dir, previous) -> StageOutput``
run by ``zfold_mbs.pipeline.run_study`` (cached by card content and code
version, atomic outputs). The report (``report.md``) puts, for every paper
figure or table, what we got beside what the paper reports.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from zfold_mbs.card import load_card
from zfold_mbs.pipeline import Stage, StageOutput

REPO_MODELS = Path(__file__).resolve().parent.parent / "models"


def default_card() -> Path:
    """The calibrated Z-fold baseline card shipped in ``models/``."""
    return REPO_MODELS / "zfold_baseline.toml"


def stage_structure(card_path: Path, out_dir: Path, previous: dict) -> StageOutput:
    """Full-order vs 11-coordinate frequencies at folds 0, 30, 60 deg (Eq. 23, 27)."""
    from zfold_mbs.basis import structural_model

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


def stages() -> list[Stage]:
    """The stages of `zfold reproduce`, in order."""
    return [
        Stage("structure", "Structure: natural frequencies (Sec. III A)", stage_structure),
    ]
