"""The accurate default structural basis ("auto") and the structure record (zfold_mbs.structure.accuracy).

References: the full-order Exudyn natural frequencies of the same linearization
(``StructuralModel.full.frequencies_hz``, an independent eigen-solve on the constraint
nullspace), the family-basis errors of docs/structure-basis.md (baseline card, fold 0:
second chain bending +15.4 %, torsion-dominated chain mode +48.4 %), and the full basis
(every structural degree of freedom) for the flutter speed.
"""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.app.cli import main
from zfold_mbs.card import load_card
from zfold_mbs.flutter import accurate
from zfold_mbs.flutter.accurate import accurate_flutter_study
from zfold_mbs.structure.accuracy import (AUTO_TOLERANCE, checked_mode_count, frequency_errors,
                                          structure_record)
from zfold_mbs.structure.basis import structural_model

ROOT = Path(__file__).resolve().parents[3]
BASELINE = ROOT / "models" / "zfold_baseline.toml"
KINKED = ROOT / "tests" / "data" / "kinked_wing_stiff.toml"


def _family(card, p):
    red = dataclasses.replace(card.reduction, structural_basis="family", vectors_per_family=p, structural_order=None)
    return dataclasses.replace(card, reduction=red)


def test_frequency_errors_pair_modes_in_ascending_order_and_flag_missing_ones():
    err = frequency_errors(np.array([1.01, 2.5]), np.array([1.0, 2.0, 3.0]), 3)
    assert err[0] == pytest.approx(0.01, rel=1e-12) and err[1] == pytest.approx(0.25, rel=1e-12)
    assert np.isinf(err[2])  # the basis has no third mode
    full = np.array([0.1, 0.5, 0.9, 1.4, 2.2, 3.0, 4.0])
    assert checked_mode_count(full, 1, None) == 3                 # lowest 3 n_c
    assert checked_mode_count(full, 1, 2.2) == 5                  # every mode up to the limit
    assert checked_mode_count(full, 1, 0.6, apriori=False) == 2


@pytest.fixture(scope="module")
def baseline():
    return load_card(BASELINE)


def test_auto_adds_vectors_until_the_lowest_modes_match_full_order(baseline):
    auto = structural_model(baseline, basis="auto")
    p = auto.card.reduction.vectors_per_family
    assert auto.card.reduction.structural_basis == "family" and p == 3
    n = 3 * baseline.n_components
    full = auto.full.frequencies_hz
    assert np.max(np.abs(auto.frequencies_hz[:n] / full[:n] - 1.0)) <= AUTO_TOLERANCE
    # the fewest vectors that do it: p = 2 misses (second torsion-dominated chain mode +17 %)
    two = structural_model(_family(baseline, 2))
    assert np.max(np.abs(two.frequencies_hz[:n] / full[:n] - 1.0)) > AUTO_TOLERANCE
    # a flutter-relevant limit of 10.1 Hz (12 full-order modes) needs one more vector per family
    wide = structural_model(baseline, basis="auto", frequency_limit_hz=10.1)
    m = int(np.count_nonzero(full <= 10.1))
    assert m == 12 and wide.card.reduction.vectors_per_family == 4
    assert np.max(np.abs(wide.frequencies_hz[:m] / full[:m] - 1.0)) <= AUTO_TOLERANCE


def test_record_of_the_paper_basis_carries_its_error_and_a_warning(baseline):
    paper = structural_model(baseline)  # the card asks for the 11-coordinate basis explicitly
    assert paper.n_q == 11
    rec = structure_record(paper, "family", frequency_limit_hz=2.6)
    # modes up to 2.6 Hz: 0.083 0.517 0.742 1.448 2.155 Hz; the 4th is +48.4 % (docs/structure-basis.md)
    assert rec.modes_checked == 5 and rec.vectors_per_family == 1 and rec.coordinates == 11
    assert rec.max_frequency_error_percent == pytest.approx(48.4, abs=0.2)
    assert rec.off and "48.4 %" in rec.warning() and rec.warning().count("\n") == 0
    full = structure_record(structural_model(baseline, basis="full"), "full", frequency_limit_hz=2.6)
    assert full.max_frequency_error_percent < 1e-3 and not full.off and full.warning() == ""


def test_flutter_json_carries_the_structure_record_and_warns_for_a_stiff_chosen_basis(capsys):
    assert main(["flutter", str(KINKED), "--json"]) == 0
    cap = capsys.readouterr()
    auto = json.loads(cap.out)
    assert cap.err == ""  # auto: no warning
    rec = auto["structure"]
    assert rec["requested"] == "auto" and rec["basis"] == "family" and rec["vectors_per_family"] == 3
    assert rec["max_frequency_error_percent"] <= 100 * AUTO_TOLERANCE
    assert rec["modes_checked"] == 9  # the lowest 3 n_c modes reach beyond twice the crossing frequency
    assert main(["flutter", str(KINKED), "--json", "--structure", "family"]) == 0
    cap = capsys.readouterr()
    fam = json.loads(cap.out)
    assert fam["structure"]["vectors_per_family"] == 1 and fam["structure"]["max_frequency_error_percent"] > 3.0
    assert cap.err.count("\n") == 1 and cap.err.startswith("warning: structural basis")
    # the stiff basis moves flutter: H at +6 % instead of L (full basis: L, 4.726 m/s; slow test below)
    assert fam["controlling_branch"] == "H" and auto["controlling_branch"] == "L"
    assert fam["flutter_speed_m_s"] > 1.05 * auto["flutter_speed_m_s"]


def test_a_wider_range_reruns_the_study_with_more_vectors(monkeypatch):
    card = load_card(KINKED)
    # highest crossing at 1.09 Hz (H): a range factor of 10 reaches 10.9 Hz, beyond the 9 modes
    # (6.1 Hz) the first pass (3 vectors per family) matches, so the study reruns with more vectors
    monkeypatch.setattr(accurate, "RANGE_FACTOR", 10.0)
    checked = accurate_flutter_study(card)
    rec = checked.structure
    assert checked.passes == 2 and rec.vectors_per_family == 4
    f_hi = max(b.neutral_frequency for b in checked.study.branches if b.status == "crossing") / (2 * np.pi)
    full = structural_model(checked.study.card).full.frequencies_hz
    assert rec.modes_checked == int(np.count_nonzero(full <= 10.0 * f_hi)) == 11
    assert rec.max_frequency_error_percent <= 100 * AUTO_TOLERANCE


@pytest.mark.slow
def test_auto_flutter_speed_matches_the_full_basis():
    card = load_card(KINKED)
    auto = accurate_flutter_study(card).study
    red = dataclasses.replace(card.reduction, structural_basis="full", structural_order=None)
    full = accurate_flutter_study(dataclasses.replace(card, reduction=red)).study
    assert auto.controlling_label == full.controlling_label == "L"
    # frequencies within 1 % over the range move U_f by about as much (measured +0.45 %)
    assert auto.flutter_speed == pytest.approx(full.flutter_speed, rel=0.01)
