"""One flutter rule (zfold_mbs.flutter.rule): `zfold flutter` and `zfold flutter-map` agree.

The two computations are independent: the CLI runs a flutter study of one
configuration (every branch tracked, L/H named at that configuration), the
map tracks the six lowest branches of a grid, names L/H once at its
reference configuration and continues them by ancestor overlap. Where both
are right they give the same controlling branch and the same V_f* (both
refine the same Eq. 21 root by Newton to 1e-13; 1e-6 is the brief's
acceptance figure). Three configurations on the -0.25 slice of the baseline
card: fold 0 (H controls), 10 deg (the L valley) and the upper end of the
located H -> L switch bracket, within 0.01 deg of the switch.

The rule itself: the bracket-end resolution test may skip a refinement only
where the refined root would also be unresolved, checked on every bracket of
the kinked test wing (full structural basis, zero structural damping), and
dropping the resolution test changes no accepted crossing.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from analyses.flutter import CrossingRule, first_crossings, refine_neutral
from zfold_mbs.app.cli import main
from zfold_mbs.card import load_card
from zfold_mbs.flutter.rule import crossing_rule
from zfold_mbs.studies.flutter_map import MapGrid, flutter_map

ROOT = Path(__file__).resolve().parents[3]
BASELINE = ROOT / "models" / "zfold_baseline.toml"
KINKED = ROOT / "tests" / "data" / "kinked_wing.toml"
OFFSET = -0.25


@pytest.fixture(scope="module")
def fmap():
    return flutter_map(load_card(BASELINE), MapGrid((OFFSET,), (0.0, 5.0, 10.0)), switch_tol_deg=0.01)


def _cli(capsys, fold: float) -> dict:
    assert main(["flutter", str(BASELINE), "--offset", str(OFFSET), "--fold", repr(fold), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("fold", [0.0, 10.0, "switch"])
def test_cli_and_map_agree(fmap, capsys, fold):
    if fold == "switch":
        (sw,) = [s for s in fmap.switches if s.from_ == "H" and s.to == "L"]
        assert sw.fold_hi - sw.fold_lo <= 0.01
        fold, branch = sw.fold_hi, sw.to
        speed = min(v for v in sw.speeds_hi.values() if v is not None)
    else:
        p = fmap.point(OFFSET, fold)
        assert p.fold_deg == fold
        branch, speed = p.controlling_branch, p.flutter_speed_vstar
    doc = _cli(capsys, fold)
    assert doc["controlling_branch"] == branch
    assert doc["flutter_speed_vstar"] == pytest.approx(speed, rel=1e-6)
    # H at fold 0, L in the valley and just past the switch (the map's sequence, docs/flutter-map.md)
    assert branch == ("H" if fold == 0.0 else "L")


def _kinked_tracked():
    from analyses.tracking import Stepper, track_branches
    from zfold_mbs.coupling.primitives import coupled_model

    # the full structural basis (every degree of freedom) at 2 beam elements per component, 38
    # coordinates: at zeta_s = 0 its high-frequency branches change sign outside the wake resolution
    card = load_card(KINKED)
    card = dataclasses.replace(card, grid=dataclasses.replace(card.grid, beam_elements=2),
                               reduction=dataclasses.replace(card.reduction, structural_basis="full"))
    cm = coupled_model(card)
    prims = cm.primitives()
    f = card.flutter
    tracked = track_branches(prims, np.linspace(f.speed_min, f.speed_max, f.speed_count), method="dense")
    return card, prims, Stepper(prims, "dense"), tracked


def test_resolution_is_checked_before_refining_and_never_drops_a_crossing():
    card, prims, stepper, tracked = _kinked_tracked()
    rule = crossing_rule(card)
    neutral, status = first_crossings(prims, tracked, rule, stepper=stepper)
    skipped = [(j, k) for j in range(tracked.n_branches) for k in rule.brackets(tracked, j)
               if not rule.bracket_resolvable(tracked, j, k)]
    assert len(skipped) >= 5 and sum(s == "unresolved" for s in status.values()) >= 5
    # the skipped brackets nearest to resolution (largest 2 pi U / |omega| at the bracket's faster
    # end), refined anyway: each root is unresolved, so skipping it changed nothing
    def reach(jk):
        j, k = jk
        return tracked.speeds[k + 1] / np.abs(tracked.eigenvalues[j, k:k + 2].imag).min()
    for j, k in sorted(skipped, key=reach, reverse=True)[:3]:
        p = refine_neutral(prims, tracked, j, k, stepper=stepper)
        assert rule.classify(p) == "unresolved"
    # the accepted crossings are the two bending-torsion branches, far inside the resolution
    assert len(neutral) == 2
    for p in neutral.values():
        rows = 2 * np.pi * p.speed / abs(p.frequency) / rule.row_length
        assert rows > 5 * rule.rows_per_wavelength


def test_rule_rejects_bad_settings():
    from analyses.errors import AnalysisInputError

    for kw in ({"inert_damping": -1.0}, {"row_length": 0.0}, {"rows_per_wavelength": 0.0},
               {"frequency_slack": 1.0}, {"divergence_frequency": float("nan")}):
        with pytest.raises(AnalysisInputError):
            CrossingRule(**kw)
