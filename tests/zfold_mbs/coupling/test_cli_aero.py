"""`zfold aero` and the undeformed card geometry, against independently built lattices."""
import json
from pathlib import Path

import numpy as np
import pytest

from aero.lattice import Surface, build_lattice, flat_chart
from aero.steady import solve_steady
from zfold_mbs.card import load_card
from zfold_mbs.app.cli import main
from zfold_mbs.coupling.geometry import component_surfaces, undeformed_lattice

MODELS = Path(__file__).resolve().parents[3] / "models"
BASELINE = MODELS / "zfold_baseline.toml"


def _folded_card(tmp_path, fold_deg):
    text = BASELINE.read_text()
    assert text.count("fold_deg = 0.0") == 1, "baseline card layout changed: update this helper"
    text = text.replace("fold_deg = 0.0", f"fold_deg = {fold_deg}")
    path = tmp_path / "folded.toml"
    path.write_text(text)
    return path


def test_zfold_geometry_is_the_analytic_fold(tmp_path):
    # Z-fold (hinge signs +1, -1): component 2 turned up by phi, component 3 parallel to 1
    phi = np.deg2rad(30.0)
    card = load_card(_folded_card(tmp_path, 30.0))
    assert card.configuration.fold_deg == 30.0
    s = component_surfaces(card)
    np.testing.assert_allclose([c.fold_angle for c in s], [0.0, phi, 0.0], atol=1e-15)
    np.testing.assert_allclose(s[2].root, [0.0, 0.75 * (1 + np.cos(phi)), 0.75 * np.sin(phi)], atol=1e-15)
    lat = undeformed_lattice(card)
    n = lat.normals.reshape(3, -1, 3)
    np.testing.assert_allclose(n[1], np.tile([0.0, -np.sin(phi), np.cos(phi)], (48, 1)), atol=1e-15)  # Eq. (1)
    np.testing.assert_allclose(n[2], np.tile([0.0, 0.0, 1.0], (48, 1)), atol=1e-15)
    # joints are shared edges; planform area projects the folded component (both halves)
    np.testing.assert_allclose(lat.vertices[1][:, 0], lat.vertices[0][:, -1], atol=1e-15)
    np.testing.assert_allclose(lat.reference_area, 2 * 0.18 * 0.75 * (2 + np.cos(phi)), rtol=1e-13)


def test_cli_json_equals_straight_wing_lattice(capsys):
    # at phi = 0 the three components are one straight 2.25 m wing of 24 x 6 panels per side:
    # an independent single-surface lattice gives the same solve up to summation order (1e-10)
    assert main(["aero", str(BASELINE), "--alpha-deg", "3", "--speed", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"CL", "CDi", "lift_N", "span_stations_m", "section_cl"}
    ref = solve_steady(build_lattice([Surface(flat_chart([0, 0, 0], [0, 2.25, 0], 0.18), 6, 24)], mirror=True),
                       np.deg2rad(3.0), speed=5.0, density=1.225)
    for key in ("CL", "CDi", "lift_N"):
        np.testing.assert_allclose(out[key], getattr(ref, key), rtol=1e-10)
    np.testing.assert_allclose(out["section_cl"], ref.section_cl, rtol=1e-10)
    np.testing.assert_allclose(out["span_stations_m"], (np.arange(24) + 0.5) * 2.25 / 24, rtol=1e-12)


def test_cli_folded_card_equals_explicit_surfaces(tmp_path, capsys):
    # fold 40 deg: the card geometry vs surfaces written out by hand from the conventions
    phi = np.deg2rad(40.0)
    assert main(["aero", str(_folded_card(tmp_path, 40.0)), "--alpha-deg", "2", "--speed", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    e2 = np.array([0.0, np.cos(phi), np.sin(phi)])
    r2 = np.array([0.0, 0.75, 0.0])
    r3 = r2 + 0.75 * e2
    surf = [Surface(flat_chart([0, 0, 0], [0, 0.75, 0], 0.18), 6, 8),
            Surface(flat_chart(r2, 0.75 * e2, 0.18), 6, 8),
            Surface(flat_chart(r3, [0, 0.75, 0], 0.18), 6, 8)]
    ref = solve_steady(build_lattice(surf, mirror=True), np.deg2rad(2.0), speed=4.0, density=1.225)
    np.testing.assert_allclose(out["CL"], ref.CL, rtol=1e-12)
    np.testing.assert_allclose(out["lift_N"], ref.lift_N, rtol=1e-12)
    # folding sheds lift: the folded CL (on the projected area) is below the flat wing's
    flat = solve_steady(undeformed_lattice(load_card(BASELINE)), np.deg2rad(2.0), speed=4.0, density=1.225)
    assert out["lift_N"] < flat.lift_N


def test_cli_table_prints_the_solution(capsys):
    assert main(["aero", str(BASELINE), "--alpha-deg", "3", "--speed", "5"]) == 0
    text = capsys.readouterr().out
    ref = solve_steady(undeformed_lattice(load_card(BASELINE)), np.deg2rad(3.0), speed=5.0, density=1.225)
    assert f"CL {ref.CL:.5f}" in text
    assert len(text.strip().splitlines()) == 3 + 24  # header, coefficients, column names, 24 stations


@pytest.mark.parametrize("argv", [
    ["--alpha-deg", "2", "--speed", "0"],
    ["--alpha-deg", "2", "--speed", "-3"],
    ["--alpha-deg", "nan", "--speed", "3"],
    ["--alpha-deg", "95", "--speed", "3"],
])
def test_cli_bad_options_exit_2_with_one_line(argv, capsys):
    assert main(["aero", str(BASELINE), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("zfold aero: error:")
