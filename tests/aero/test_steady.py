"""Steady lattice solve against docs/references.md Sec. 2 and analytic limits."""
import numpy as np
import pytest

from aero.errors import AeroInputError
from aero.lattice import Surface, build_lattice, flat_chart
from aero.steady import _trefftz_drag, solve_steady

ALPHA = np.deg2rad(1.0)


def _rect(aspect, chord_panels, span_panels_half, mirror=True, chord=1.0):
    half = 0.5 * aspect * chord
    if mirror:
        return build_lattice([Surface(flat_chart([0, 0, 0], [0, half, 0], chord), chord_panels, span_panels_half)],
                             mirror=True)
    return build_lattice([Surface(flat_chart([0, -half, 0], [0, 2 * half, 0], chord), chord_panels,
                                  2 * span_panels_half)])


@pytest.mark.parametrize("aspect, span_full, reference", [(4, 80, 3.61), (8, 80, 4.59), (25, 160, 5.58)])
def test_lift_slope_rectangular_wing(aspect, span_full, reference):
    # docs/references.md Sec. 2: converged lattice values (8 chordwise, 40-160 uniform spanwise
    # panels, far trailing legs). Like-for-like: 8 chordwise, uniform spanwise in that range,
    # semi-infinite legs. Uniform spacing is still ~0.5 % per doubling above the converged value,
    # which the 2 % tolerance covers with margin.
    res = solve_steady(_rect(aspect, 8, span_full // 2), ALPHA, speed=10.0)
    slope = res.CL / np.sin(ALPHA)  # lift is exactly linear in sin(alpha) here
    assert abs(slope / reference - 1) < 0.02


def test_very_high_aspect_ratio_tends_to_two_pi():
    # Sec. 2: as AR grows the slope tends to 2 pi (an 8 x 8 lattice is ~1 % below); 2 % tolerance
    res = solve_steady(_rect(1000.0, 8, 8), ALPHA)
    assert abs(res.CL / np.sin(ALPHA) / (2 * np.pi) - 1) < 0.02
    # mid-span section lift is the 2-D value as well (same tolerance)
    assert abs(res.section_cl[0] / np.sin(ALPHA) / (2 * np.pi) - 1) < 0.02
    # strip loads integrate to the total lift (bookkeeping of span stations and areas)
    q = 0.5 * 1.225 * 1.0
    lat = _rect(1000.0, 8, 8)
    strip_area = np.bincount(lat.strip_of_panel, weights=lat.areas)
    np.testing.assert_allclose(2 * q * (res.section_cl * strip_area).sum(), res.lift_N, rtol=1e-12)
    np.testing.assert_allclose(res.span_stations_m, (np.arange(8) + 0.5) * 500.0 / 8, rtol=1e-12)


def test_mirrored_half_equals_explicit_full_span():
    # images add influence without unknowns: identical to the explicit full-span lattice up to
    # rounding in the summation order (1e-10)
    half = solve_steady(_rect(6.0, 4, 10, mirror=True), ALPHA, speed=12.0, density=1.1)
    full = solve_steady(_rect(6.0, 4, 10, mirror=False), ALPHA, speed=12.0, density=1.1)
    for key in ("CL", "CDi", "lift_N"):
        np.testing.assert_allclose(getattr(half, key), getattr(full, key), rtol=1e-10)
    g_full = full.circulation.reshape(4, 20)[:, 10:].ravel()
    np.testing.assert_allclose(half.circulation, g_full, rtol=1e-10)


def test_trefftz_drag_of_elliptic_loading():
    # analytic: Gamma = G0 sqrt(1 - (2y/b)^2) gives D = (pi/8) rho G0^2; strip-averaged loading
    # on 200 strips per half converges as 1/n (0.19 % here), tolerance 0.5 %
    b, n = 10.0, 200
    lat = build_lattice([Surface(flat_chart([0, 0, 0], [0, b / 2, 0], 1.0), 1, n)], mirror=True)
    yy = np.linspace(0, b / 2, n + 1)
    prim = 0.5 * (yy * np.sqrt(1 - (2 * yy / b) ** 2) + b / 2 * np.arcsin(2 * yy / b))
    gamma = -(prim[1:] - prim[:-1]) / (yy[1] - yy[0])  # negative ring circulation = positive lift
    drag = _trefftz_drag(lat, gamma, np.array([1.0, 0, 0]), 1.0)
    assert abs(drag / (np.pi / 8) - 1) < 5e-3


def test_rectangular_span_efficiency_below_one_and_planar_consistency():
    # Munk: a planar wake has e <= 1, with equality only for elliptic loading, so a rectangular
    # wing must give e < 1; lifting-line estimates for AR 8 are e ~ 0.95-0.98, and a sign or
    # factor-2 error in the Trefftz sum would leave the (0.93, 1) window
    res = solve_steady(_rect(8.0, 8, 40), ALPHA)
    e = res.CL ** 2 / (np.pi * 8.0 * res.CDi)
    assert 0.93 < e < 1.0


def test_finite_far_wake_converges_to_horseshoes():
    # closed wake strips of length 1e4 spans differ from semi-infinite legs by O(b/L) = 1e-4
    lat = _rect(4.0, 4, 8)
    inf = solve_steady(lat, ALPHA)
    far = solve_steady(lat, ALPHA, wake_length=4e4)
    assert abs(far.CL / inf.CL - 1) < 1e-4


@pytest.mark.parametrize("kwargs", [dict(speed=0.0), dict(speed=-3.0), dict(density=0.0),
                                    dict(alpha=np.nan), dict(wake_length=0.0), dict(wake_length=-1.0),
                                    dict(wake_direction=(0.0, 0.0, 0.0))])
def test_bad_input_raises(kwargs):
    args = dict(alpha=ALPHA) | kwargs
    with pytest.raises(AeroInputError):
        solve_steady(_rect(4.0, 2, 2), **args)
