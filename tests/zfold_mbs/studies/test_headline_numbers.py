"""The README's results table, row by row, as regression tests.

Where the numbers come from: ``zfold reproduce --out results`` runs the stage
``flutter_map`` of ``zfold_mbs/app/reproduce.py`` (the 78-point paper grid,
offsets -0.35:0.05:-0.10 x folds 0:5:60 deg, switches located to 0.01 deg) on
``models/zfold_baseline.toml`` and prints them in ``results/report.md``; the
README table and the card header copy them. No independent reference exists
(the section properties are calibrated), so these are regression pins: the
tolerance of each is half a unit of the last digit the README prints, plus the
bracket half-width of a located switch. A change that moves a headline number
fails here, and README, report and these tests then change together.

The default suite checks the -0.25 slice around the valley (folds 5, 10, 15 deg,
switches to 0.05 deg; a subset of the paper grid, so the same numbers) and the
Goland row (``test_goland``); the whole 78-point map is the slow test below.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from zfold_mbs.card import load_card
from zfold_mbs.studies.flutter_map import MapGrid, flutter_map

CARD = Path(__file__).resolve().parents[3] / "models" / "zfold_baseline.toml"

# README "What it reproduces" (the Z-fold rows), to the digits printed there
SWITCHES_DEG = (("H", "L", 8.34), ("L", "H", 14.51))    # -0.25 slice controlling branch
VALLEY_FOLD, VALLEY_VSTAR, VALLEY_F_L = 10.0, 2.03, 0.150
F_H = {5.0: 0.293, 15.0: 0.279}    # README "0.29"; both neighbours as in the card header (0.293, 0.279)
HINGE_SHARE_MAX_PERCENT = 0.18     # README "<= 0.18 %"


def _check_slice(fmap, switch_tol_deg):
    sl = {p.fold_deg: p for p in fmap.slice(-0.25)}
    sw = [s for s in fmap.switches if abs(s.offset + 0.25) < 1e-9 and s.fold_deg <= 20.0]
    assert [(s.from_, s.to) for s in sw] == [(a, b) for a, b, _ in SWITCHES_DEG]
    for s, (_, _, deg) in zip(sw, SWITCHES_DEG):
        # README rounding (0.005) + half the final bracket (the switch is its midpoint)
        assert s.fold_deg == pytest.approx(deg, abs=0.005 + switch_tol_deg / 2)
    valley = sl[VALLEY_FOLD]
    assert valley.controlling_branch == "L"
    assert valley.flutter_speed_vstar == pytest.approx(VALLEY_VSTAR, abs=0.005)
    assert valley.flutter_frequency_ratio == pytest.approx(VALLEY_F_L, abs=0.0005)
    for fold, f_h in F_H.items():
        assert sl[fold].controlling_branch == "H"
        assert sl[fold].flutter_frequency_ratio == pytest.approx(f_h, abs=0.0005)


def test_valley_and_switches_on_the_minus_025_slice():
    # the valley and its neighbours on the -0.25 slice of the paper grid (three folds, ~8 s)
    fmap = flutter_map(load_card(CARD), MapGrid((-0.25,), (5.0, 10.0, 15.0)), workers=1, switch_tol_deg=0.05)
    _check_slice(fmap, 0.05)
    assert all(p.flutter_speed_vstar is not None for p in fmap.points)
    shares = [p.hinge_share for p in fmap.points if p.hinge_share is not None]
    assert shares and 100 * max(shares) <= HINGE_SHARE_MAX_PERCENT + 0.005


@pytest.mark.slow
def test_paper_map_headline_numbers():
    fmap = flutter_map(load_card(CARD), MapGrid.paper(), workers=2, progress=False)
    # README: "78 of 78" finite flutter speeds (paper: 78 of 78)
    assert len(fmap.points) == 78
    assert sum(p.flutter_speed_vstar is not None for p in fmap.points) == 78
    _check_slice(fmap, 0.01)
    shares = [p.hinge_share for p in fmap.points if p.hinge_share is not None]
    assert len(shares) == 78 and 100 * max(shares) <= HINGE_SHARE_MAX_PERCENT + 0.005
