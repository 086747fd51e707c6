"""`zfold double-hopf` end to end on the baseline card (slow: ~20 s CPU, ~50 s on a shared machine).

References: the flutter map's located switches on four offset slices (independent
per-configuration sweeps with continued labels) for the curves; ``resonant_point``
from the map-free start for the point; the paper's schema of Table 4 for the keys.
"""
import json

import pytest

from zfold_mbs.app.cli import main
from zfold_mbs.bifurcation import resonant_point
from zfold_mbs.card import load_card
from zfold_mbs.studies.flutter_map import MapGrid, flutter_map

CARD = "models/zfold_baseline.toml"


@pytest.mark.slow
def test_double_hopf_command(tmp_path, capsys):
    assert main(["double-hopf", CARD, "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "double_hopf.json").read_text())
    assert (tmp_path / "fig13_double_hopf.png").stat().st_size > 0
    assert (tmp_path / "fig15_unfolding.png").stat().st_size > 0
    p = doc["point"]
    ref = resonant_point(load_card(CARD))
    assert p["offset"] == pytest.approx(ref.offset, abs=1e-7)
    assert p["fold_deg"] == pytest.approx(ref.fold_deg, abs=1e-5)
    assert p["vstar"] == pytest.approx(ref.vstar, rel=1e-7)
    assert p["omega_H_rad_s"] / p["omega_L_rad_s"] == pytest.approx(2.0, abs=1e-9)
    assert {c["name"] for c in doc["curves"]} == {"low", "high"}
    assert doc["chart"]["max_eigenvalue_rel_error"] < 1e-3
    assert doc["unfolding"]["condition_scaled"] == pytest.approx(
        doc["unfolding"]["singular_values_scaled"][0] / doc["unfolding"]["singular_values_scaled"][2])
    # the curves through the map's switches at four offsets (map bracket 0.01 deg + chart error)
    fmap = flutter_map(load_card(CARD), MapGrid((-0.35, -0.30, -0.25, -0.20), (5.0, 10.0, 15.0, 20.0)),
                       workers=1, switch_tol_deg=0.01)
    rows = {r["offset"]: r for r in doc["curve_folds"]}
    n = 0
    for s in fmap.switches:
        if 5.0 < s.fold_deg < 20.0:
            key = "low_fold_deg" if s.from_ == "H" else "high_fold_deg"
            assert rows[s.offset][key] == pytest.approx(s.fold_deg, abs=0.02), (s.offset, s.from_)
            n += 1
    assert n == 8
