"""The 1:2 resonant point of the baseline card (paper Eq. 38-39, Table 4) and its chart (Eq. 35-37).

References: the point is re-evaluated by the plain ``zfold flutter --offset --fold``
path (an independent neutral-speed computation: speed sweep, tracking, Newton on
Re lam(U) = 0); the chart's Eq. (37) actions are checked against central
differences of the direct descriptor (every configuration linearized afresh) and
of the chart itself.
"""
import json

import numpy as np
import pytest

from analyses.continuation import fd_jacobian
from zfold_mbs.app.cli import main
from zfold_mbs.bifurcation import resonant_point
from zfold_mbs.bifurcation.direct import DirectDescriptor
from zfold_mbs.bifurcation.local_chart import ChartDescriptor, chart_error, wing_chart
from zfold_mbs.bifurcation.resonant import BOX_WIDTHS
from zfold_mbs.card import load_card

CARD = "models/zfold_baseline.toml"


@pytest.fixture(scope="module")
def point():
    return resonant_point(load_card(CARD))


@pytest.fixture(scope="module")
def chart(point):
    return wing_chart(load_card(CARD), point.x[:2])


def test_point_through_plain_flutter_path(point, capsys):
    """L and H are neutral at the same V* and omega_H / omega_L = 2 in `zfold flutter --offset --fold`.

    Tolerances: the point solves Eq. (38) to |F| <= 1e-9 omega_0; with the weakest speed
    action d beta_L / dV* ~ 2e-3 omega_0 (J_U row 1) that is a V* uncertainty of ~5e-7,
    and the flutter study refines each neutral speed by Newton to round-off.
    """
    assert np.max(np.abs(point.conditions)) <= 1e-9
    rc = main(["flutter", CARD, "--offset", repr(point.offset), "--fold", repr(point.fold_deg), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    br = {b["label"]: b for b in doc["branches"]}
    UL, UH = br["L"]["neutral_speed_m_s"], br["H"]["neutral_speed_m_s"]
    wL, wH = br["L"]["neutral_frequency_rad_s"], br["H"]["neutral_frequency_rad_s"]
    assert UL == pytest.approx(point.speed, rel=2e-6)
    assert UH == pytest.approx(point.speed, rel=2e-6)
    assert abs(UL - UH) / point.speed <= 2e-6
    assert wH / wL == pytest.approx(2.0, abs=1e-7)
    assert doc["flutter_speed_m_s"] == pytest.approx(point.speed, rel=2e-6)


def test_point_nondegenerate(point):
    """Sec. V A: both pairs simple and the rest of the spectrum left of the imaginary axis;
    Eq. (22) normalization w^H E v = 1 of the exported eigenvectors."""
    assert point.separation > 1e-3
    assert point.spectral_gap < 0.0
    E = point.pencil.E
    for b in ("L", "H"):
        v, w = point.right[b], point.left[b]
        assert np.vdot(w, E @ v) == pytest.approx(1.0, abs=1e-10)
        r = point.pencil.L @ v - point.eigenvalues[b] * (E @ v)
        assert np.linalg.norm(r) <= 1e-9 * np.linalg.norm(point.pencil.L)


def test_chart_actions_against_direct_differences(point, chart):
    """Eq. (37) on the chart vs central differences of the direct descriptor.

    The chart is a quadratic fit on a box of half-widths (0.05, 2.5 deg): its derivative error
    is O(h^2) of the neglected cubic content (fit residuals ~1e-6); measured 3e-4 relative to
    the largest entry, tolerance 3e-3.
    """
    cd = ChartDescriptor(chart, point.eigenvalues)
    dd = DirectDescriptor(load_card(CARD), point.eigenvalues)
    Jc, Jd = cd.jacobian(point.x), dd.jacobian(point.x)
    assert np.max(np.abs(Jc - Jd)) <= 3e-3 * np.max(np.abs(Jd))
    # the speed column is exact in both (U, U^2 factors): only round-off and FD error remain
    assert np.allclose(Jc[:, 2], Jd[:, 2], rtol=1e-3, atol=1e-6 * np.max(np.abs(Jd)))


def test_chart_actions_exact_on_the_chart(point, chart):
    """Eq. (37) with the chart derivatives equals central differences of the chart's own eigenvalues
    (the chart is smooth; FD error ~ eps^(2/3) ~ 1e-10 relative)."""
    cd = ChartDescriptor(chart, point.eigenvalues)
    Jc = cd.jacobian(point.x)
    Jfd = fd_jacobian(cd.conditions, point.x, BOX_WIDTHS)
    assert np.max(np.abs(Jc - Jfd)) <= 1e-6 * np.max(np.abs(Jc))


def test_chart_error_off_sample(point, chart):
    """Chart eigenvalues of L and H vs the direct descriptor at off-stencil points of the box
    (O(h^3) truncation of the quadratic chart; measured 4e-5 relative, tolerance 1e-3)."""
    cd = ChartDescriptor(chart, point.eigenvalues)
    dd = DirectDescriptor(load_card(CARD), point.eigenvalues)
    pts = [(*chart.box.physical(np.array(m)), point.vstar) for m in ((0.5, 0.5), (-0.5, -0.5), (0.5, -0.5))]
    err = chart_error(cd, dd, pts)
    assert err.max_relative <= 1e-3
    # at a stencil node the fit is nearly interpolating (least squares on 9 nodes, residual ~1e-6)
    node = chart_error(cd, dd, [(*chart.box.center, point.vstar)])
    assert node.max_relative <= err.max_relative + 1e-5


def test_chart_newton_reevaluated(point, chart):
    """Newton on the chart (Eq. 80) lands within the chart error of the direct point: the direct
    residuals at the chart solution are of the chart's eigenvalue error (Table 4's small residuals)."""
    from analyses.continuation import newton_scaled

    cd = ChartDescriptor(chart, point.eigenvalues)
    r = newton_scaled(cd.conditions, point.x, jac=cd.jacobian, scale=np.array(BOX_WIDTHS), ftol=1e-13, xtol=1e-13)
    assert r.converged
    dd = DirectDescriptor(load_card(CARD), point.eigenvalues)
    res = dd.conditions(r.x)
    assert np.max(np.abs(res)) <= 1e-5
    assert np.max(np.abs((r.x - point.x) / np.array(BOX_WIDTHS))) <= 1e-3


def test_double_hopf_bad_seed_folds(tmp_path, capsys):
    rc = main(["double-hopf", CARD, "--out", str(tmp_path), "--seed-folds", "10:5:1"])
    assert rc == 2
    assert "--seed-folds" in capsys.readouterr().err
