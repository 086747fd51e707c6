"""Crossing-resolution record carried by flutter.json and flutter_map.json (Eq. 73 validity).

References: the rows-per-wavelength formula by hand, the map's V*/f* form
against the dimensional form of the same crossing (the Goland study's record
against its own crossing is in test_goland).
"""
import math
from pathlib import Path

import pytest

from zfold_mbs.card import load_card
from zfold_mbs.flutter.resolution import ROWS_PER_WAVELENGTH, map_resolution, rows_per_wavelength
from zfold_mbs.studies.flutter_map import BranchValue, FlutterMap, MapGrid, MapPoint

MODELS = Path(__file__).resolve().parents[3] / "models"


def test_rows_per_wavelength_by_hand():
    # U = 10 m/s, omega = 2 pi rad/s: wavelength 10 m; rows of 0.3 x 0.18 = 0.054 m -> 185.19 rows
    assert rows_per_wavelength(10.0, 2 * math.pi, 0.30, 0.18) == pytest.approx(10.0 / 0.054, rel=1e-14)
    assert rows_per_wavelength(10.0, 0.0, 0.30, 0.18) == math.inf


def test_map_record_equals_the_dimensional_form_and_lists_under_resolved_points():
    card = load_card(MODELS / "zfold_baseline.toml")
    c, w0 = card.components[0].chord, card.model.omega0
    b = c / 2

    def pt(fold, vstar, fr):
        return MapPoint(offset=-0.25, fold_deg=fold, L=BranchValue(vstar, fr), H=BranchValue(None, None),
                        controlling_branch="L", flutter_speed_vstar=vstar, flutter_frequency_ratio=fr)

    # the second point is chosen to have 5 rows per wavelength: V* = 5 f* ws / pi
    ws = card.grid.wake_spacing
    pts = (pt(0.0, 2.0, 0.15), pt(5.0, 5 * 0.3 * ws / math.pi, 0.3), pt(10.0, None, None))
    rec = map_resolution(FlutterMap(MapGrid((-0.25,), (0.0, 5.0, 10.0)), pts, ()), card)
    dimensional = rows_per_wavelength(2.0 * b * w0, 0.15 * w0, ws, c)
    assert rec["min_rows_per_wavelength"] == pytest.approx(5.0, rel=1e-12)
    assert [p["fold_deg"] for p in rec["under_resolved_points"]] == [5.0]
    assert math.pi * 2.0 / (0.15 * ws) == pytest.approx(dimensional, rel=1e-12)
    assert (rec["finite_points"], rec["points"], rec["rows_per_wavelength_required"]) == (2, 3, ROWS_PER_WAVELENGTH)

