"""Pseudo-arclength continuation, scaled Newton (Eq. 80), unfolding spectra (Eq. 45).

All references are analytic curves, roots and singular values.
"""
import numpy as np
import pytest

from analyses.continuation import (ContinuationSettings, continue_curve, fd_jacobian,
                                   newton_scaled, unfolding_singular_values)
from analyses.errors import AnalysisInputError

# Corrector tolerance 1e-12 on ||F||; the curves below have O(1) curvature,
# so located points are accurate to ~1e-12, well inside the 1e-8 targets.
LOCATE_TOL = 1e-8


def circle(x):
    return np.array([x[0] ** 2 + x[1] ** 2 - 1.0])


def circle_jac(x):
    return np.array([[2 * x[0], 2 * x[1]]])


@pytest.mark.parametrize("jac", [circle_jac, None], ids=["analytic", "central-fd"])
def test_circle_turning_points_and_monitor(jac):
    # x = (x, mu), parameter mu (last): turning points (0, +-1); the monitor
    # x - mu vanishes at +-(1/sqrt2, 1/sqrt2).
    res = continue_curve(circle, [0.8, 0.6], jac, monitors={"diag": lambda x: x[0] - x[1]})
    assert res.status == "closed"
    assert np.max(res.residuals) < 1e-8
    assert np.max(np.abs(np.hypot(res.points[:, 0], res.points[:, 1]) - 1)) < 1e-8
    turning = sorted(e.x[1] for e in res.events_of("turning"))
    assert len(turning) == 2
    np.testing.assert_allclose(turning, [-1.0, 1.0], atol=LOCATE_TOL)
    for e in res.events_of("turning"):
        assert abs(e.x[0]) < LOCATE_TOL
        assert abs(e.tangent[1]) < LOCATE_TOL           # tangent purely along x there
    diag = sorted(e.x[0] for e in res.events_of("monitor"))
    np.testing.assert_allclose(diag, [-2 ** -0.5, 2 ** -0.5], atol=LOCATE_TOL)
    # the curve (in unit scale) is traced once: total arclength 2 pi up to the
    # closing gap, which is below one step
    assert 2 * np.pi - 0.25 < res.arclength[-1] < 2 * np.pi


def test_s_curve_two_folds():
    # x^3 - x - mu = 0, parameter mu: folds at x = -+1/sqrt3, mu = +-2/(3 sqrt3)
    F = lambda x: np.array([x[0] ** 3 - x[0] - x[1]])
    res = continue_curve(F, [-1.5, -1.875], direction=[1.0, 0.0],
                         bounds=([-1.6, -5.0], [1.6, 5.0]))
    assert res.status == "bounds"
    assert np.max(res.residuals) < 1e-8
    folds = sorted((e.x for e in res.events_of("turning")), key=lambda x: x[0])
    assert len(folds) == 2
    r = 1 / np.sqrt(3)
    np.testing.assert_allclose(folds[0], [-r, 2 * r / 3], atol=LOCATE_TOL)
    np.testing.assert_allclose(folds[1], [r, -2 * r / 3], atol=LOCATE_TOL)


def test_space_curve_with_two_equations():
    # F: R^3 -> R^2, sphere cut by the plane z = x (a tilted great circle),
    # like beta_L = beta_H = 0 over (eps_A, phi, V*). Tangent ~ grad F1 x
    # grad F2 = (2y, -2(x + z), 2y): turning points in z where y = 0, i.e.
    # x = z = +-1/sqrt2; the monitor y - 1/2 vanishes at x = z = +-sqrt(3/8).
    F = lambda x: np.array([x @ x - 1.0, x[2] - x[0]])
    res = continue_curve(F, [0.1, 0.95, 0.1], monitors={"y": lambda x: x[1] - 0.5})
    assert res.status == "closed"
    assert np.max(res.residuals) < 1e-8
    turning = sorted(e.x[2] for e in res.events_of("turning"))
    np.testing.assert_allclose(turning, [-2 ** -0.5, 2 ** -0.5], atol=LOCATE_TOL)
    for e in res.events_of("turning"):
        np.testing.assert_allclose(e.x, [e.x[2], 0.0, e.x[2]], atol=LOCATE_TOL)
    hits = sorted(e.x[0] for e in res.events_of("monitor"))
    np.testing.assert_allclose(hits, [-np.sqrt(3 / 8), np.sqrt(3 / 8)], atol=LOCATE_TOL)


def test_scaled_ellipse():
    # (x / 1e-3)^2 + (mu / 1e3)^2 = 1: widths 1e-3 and 1e3; with scale the
    # curve is the unit circle in box units. Turning points mu = +-1e3.
    F = lambda x: np.array([(x[0] / 1e-3) ** 2 + (x[1] / 1e3) ** 2 - 1.0])
    res = continue_curve(F, [0.6e-3, 0.8e3], scale=[1e-3, 1e3])
    assert res.status == "closed"
    assert np.max(res.residuals) < 1e-8
    turning = sorted(e.x[1] for e in res.events_of("turning"))
    np.testing.assert_allclose(turning, [-1e3, 1e3], rtol=LOCATE_TOL)


def test_step_grows_on_quick_convergence():
    settings = ContinuationSettings(step=1e-3, max_step=0.1, max_steps=400)
    res = continue_curve(circle, [0.8, 0.6], circle_jac, settings=settings)
    chords = np.linalg.norm(np.diff(res.points, axis=0), axis=1)
    assert chords[0] == pytest.approx(1e-3, rel=1e-3)     # first step as set
    assert np.max(chords) == pytest.approx(0.1, rel=1e-2)  # grown to max_step
    assert res.status == "closed"


def test_step_shrinks_on_failure():
    # a circle of radius 0.05 met with steps of 0.2: the first predictors
    # leave the curve by four radii, the corrector or the turn-angle guard
    # rejects them, and halving brings the step down until it is traced.
    r0 = 0.05
    F = lambda x: np.array([x[0] ** 2 + x[1] ** 2 - r0 ** 2])
    res = continue_curve(F, [0.03, 0.04], settings=ContinuationSettings(step=0.2, max_step=0.2))
    assert res.steps_rejected >= 1
    assert res.status == "closed"
    assert np.max(res.residuals) < 1e-8
    chords = np.linalg.norm(np.diff(res.points, axis=0), axis=1)
    assert np.max(chords) < r0              # every accepted step was shrunk
    turning = sorted(e.x[1] for e in res.events_of("turning"))
    np.testing.assert_allclose(turning, [-r0, r0], atol=LOCATE_TOL)


def root_system(y):
    # Himmelblau-like with transcendental terms; root (3, 2) by construction
    return np.array([y[0] ** 2 + y[1] - 11.0 + np.sin(y[0] - 3.0),
                     y[0] + y[1] ** 2 - 7.0 + np.expm1(y[1] - 2.0)])


def root_system_jac(y):
    return np.array([[2 * y[0] + np.cos(y[0] - 3.0), 1.0],
                     [1.0, 2 * y[1] + np.exp(y[1] - 2.0)]])


WIDTHS = np.array([1e-6, 1e5])
ROWS = np.array([1e7, 1e-4])


def badly_scaled(x):
    # unknowns of size 1e-6 and 1e5, equations of size 1e7 and 1e-4;
    # analytic root x* = WIDTHS * (3, 2)
    return ROWS * root_system(x / WIDTHS)


def badly_scaled_jac(x):
    return ROWS[:, None] * root_system_jac(x / WIDTHS) / WIDTHS[None, :]


@pytest.mark.parametrize("scale", ["columns", "widths"])
def test_scaled_newton_badly_scaled_root(scale):
    x0 = WIDTHS * np.array([3.4, 1.7])
    if scale == "columns":
        out = newton_scaled(badly_scaled, x0, badly_scaled_jac, scale="columns", ftol=1e-20)
    else:
        # central differences with steps proportional to the widths; with
        # unit typical sizes the steps would exceed x_0 ~ 3e-6 and the
        # iteration drops to linear convergence (20 iterations)
        out = newton_scaled(badly_scaled, x0, None, scale=WIDTHS, ftol=1e-20)
    assert out.converged
    # quadratic convergence on an O(1) problem in box units: rounding-level
    np.testing.assert_allclose(out.x, WIDTHS * np.array([3.0, 2.0]), rtol=1e-12)
    assert out.iterations <= 7


def test_fd_jacobian_matches_analytic():
    x = np.array([2.5e-6, 1.5e5])
    J = fd_jacobian(badly_scaled, x, typical=WIDTHS)
    # central differences: truncation h^2 ~ eps^(2/3) ~ 4e-11 relative in box
    # units, rounding of the same order
    np.testing.assert_allclose(J, badly_scaled_jac(x), rtol=1e-8)


def test_unfolding_singular_values_raw_and_scaled():
    # J = Q diag(s): singular values s; J diag(w) = Q diag(s w): singular
    # values s * w, exactly, for orthogonal Q.
    q, _ = np.linalg.qr(np.random.default_rng(5).standard_normal((3, 3)))
    s = np.array([22.76, 6.3006, 0.025411])
    w = np.array([0.01, 0.2, 3.0])
    spec = unfolding_singular_values(q * s[None, :], w)
    np.testing.assert_allclose(spec.raw, s, rtol=1e-12)
    np.testing.assert_allclose(spec.scaled, np.sort(s * w)[::-1], rtol=1e-12)
    assert spec.condition_scaled == pytest.approx(np.max(s * w) / np.min(s * w), rel=1e-12)


def test_bad_input_raises():
    with pytest.raises(AnalysisInputError, match="equations"):
        continue_curve(lambda x: np.array([x[0], x[1]]), [0.0, 1.0])
    with pytest.raises(AnalysisInputError, match="min_step"):
        ContinuationSettings(step=1.0, max_step=0.5)
    with pytest.raises(AnalysisInputError, match="square"):
        newton_scaled(circle, [1.0, 0.0])
    with pytest.raises(AnalysisInputError, match="widths"):
        unfolding_singular_values(np.eye(3), [1.0, 0.0, 1.0])
