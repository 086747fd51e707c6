"""Local primitive chart (Eq. 36) and eigenvalue action (Eq. 37).

References: exact quadratic matrix functions (the chart must reproduce them
to rounding), an analytic least-squares residual, central finite
differences of the chart derivative, and the O(h^3) truncation rate of a
quadratic chart of a smooth non-polynomial function.
"""
import numpy as np
import pytest

from analyses.chart import (ChartBox, eigenvalue_action, exponents, fit_chart,
                            fit_chart_function, fit_chart_set, pencil_actions, stencil)
from analyses.descriptor import Primitives, assemble
from analyses.errors import AnalysisInputError

# A box like the paper's: eps_A around -0.243 with width 0.05, phi around
# 12.65 deg with width 2.5 deg (radians inside).
BOX = ChartBox(center=[-0.243, np.radians(12.65)], half_width=[0.05, np.radians(2.5)])
RNG = np.random.default_rng(7)
SHAPE = (3, 4)
# six complex coefficient matrices in normalized coordinates: 00, 10, 01, 20, 11, 02
COEF = RNG.standard_normal((6,) + SHAPE) + 1j * RNG.standard_normal((6,) + SHAPE)


def quadratic(mu):
    e, p = BOX.normalize(mu)
    basis = np.array([1.0, e, p, e * e, e * p, p * p])
    return np.tensordot(basis, COEF, axes=(0, 0))


def quadratic_derivative(mu):
    e, p = BOX.normalize(mu)
    de = COEF[1] + 2 * COEF[3] * e + COEF[4] * p
    dp = COEF[2] + COEF[4] * e + 2 * COEF[5] * p
    return np.stack([de / BOX.half_width[0], dp / BOX.half_width[1]])


def test_exponent_order_matches_eq36():
    assert exponents(2) == [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]


@pytest.mark.parametrize("kind", ["tensor", "minimal"])
def test_quadratic_data_recovered_exactly(kind):
    chart = fit_chart_function(BOX, quadratic, kind)
    # coefficients are O(1) and the design matrix is well conditioned
    # (entries 0, +-1): recovery is limited by rounding only, ~1e-15.
    np.testing.assert_allclose(chart.coefficients, COEF, rtol=0, atol=1e-12)
    for mu_hat in RNG.uniform(-1.5, 1.5, size=(5, 2)):   # also outside the box
        mu = BOX.physical(mu_hat)
        ref = quadratic(mu)
        assert np.max(np.abs(chart(mu) - ref)) <= 1e-12 * np.max(np.abs(ref))
        dref = quadratic_derivative(mu)
        assert np.max(np.abs(chart.derivative(mu) - dref)) <= 1e-12 * np.max(np.abs(dref))
    assert chart.residual < 1e-14


def test_derivative_equals_central_differences():
    chart = fit_chart_function(BOX, quadratic)
    mu = BOX.physical([0.3, -0.7])
    d = chart.derivative(mu)
    for a in range(2):
        h = 1e-4 * BOX.half_width[a]
        step = np.zeros(2)
        step[a] = h
        fd = (chart(mu + step) - chart(mu - step)) / (2 * h)
        # central differences are exact for quadratics up to rounding,
        # eps * |P| / (h / half_width) ~ 1e-12 relative
        assert np.max(np.abs(fd - d[a])) <= 1e-8 * np.max(np.abs(d[a]))


def test_tensor_residual_of_quartic_is_analytic():
    # e^2 p^2 on the 3x3 grid: by symmetry only 1, e^2, p^2 enter the fit,
    # the normal equations give c0 = -4/9, c = 2/3, and the residual is
    # (1/9 on 4 corners, -2/9 on 4 edges, 4/9 at the centre): norm 2/3,
    # data norm 2, relative residual 1/3.
    pts = stencil(2, "tensor")
    samples = (pts[:, 0] ** 2 * pts[:, 1] ** 2)[:, None, None]
    chart = fit_chart(ChartBox([0.0, 0.0], [1.0, 1.0]), samples)
    assert chart.residual == pytest.approx(1.0 / 3.0, abs=1e-14)
    minimal = fit_chart(ChartBox([0.0, 0.0], [1.0, 1.0]),
                        (lambda s: (s[:, 0] ** 2 * s[:, 1] ** 2)[:, None])(stencil(2, "minimal")),
                        "minimal")
    assert minimal.residual < 1e-15      # interpolation: zero by construction


def smooth(mu):
    e, p = mu
    return np.array([[np.exp(2 * e) * np.cos(3 * p), np.sin(e + 2 * p)],
                     [1.0 / (1.5 + e - p), np.exp(1j * (e * p + p))]])


def smooth_derivative(mu):
    e, p = mu
    q = 1.5 + e - p
    de = [[2 * np.exp(2 * e) * np.cos(3 * p), np.cos(e + 2 * p)],
          [-1 / q**2, 1j * p * np.exp(1j * (e * p + p))]]
    dp = [[-3 * np.exp(2 * e) * np.sin(3 * p), 2 * np.cos(e + 2 * p)],
          [1 / q**2, 1j * (e + 1) * np.exp(1j * (e * p + p))]]
    return np.array([de, dp])


@pytest.mark.parametrize("kind", ["tensor", "minimal"])
def test_chart_error_rate_is_cubic(kind):
    centre = np.array([0.1, -0.2])
    mu_hat = np.array([0.5, -0.3])          # interior, off the stencil
    hs = np.array([0.04, 0.02, 0.01, 0.005])
    err, derr = [], []
    for h in hs:
        box = ChartBox(centre, [h, h])
        chart = fit_chart_function(box, smooth, kind)
        mu = box.physical(mu_hat)
        err.append(np.max(np.abs(chart(mu) - smooth(mu))))
        derr.append(np.max(np.abs(chart.derivative(mu) - smooth_derivative(mu))))
    rate = np.polyfit(np.log(hs), np.log(err), 1)[0]
    drate = np.polyfit(np.log(hs), np.log(derr), 1)[0]
    # quadratic truncation: value error O(h^3), derivative error O(h^2);
    # the h^4 terms shift the fitted slope by O(h) (0.03 here);
    # errors stay >= 1e-7, far above rounding.
    assert rate == pytest.approx(3.0, abs=0.1)
    assert drate == pytest.approx(2.0, abs=0.1)


def primitives(mu):
    e, p = BOX.normalize(mu)
    base = {"A1": (4, 4), "B1": (4, 7), "C1": (5, 4), "Nq1": (7, 5), "Ms": (5, 5)}
    rng = np.random.default_rng(3)
    out = {}
    for name, shape in base.items():
        c = rng.standard_normal((6,) + shape)
        out[name] = c[0] + c[1] * e + c[2] * p + c[3] * e * e + c[4] * e * p + c[5] * p * p
    return out


def test_chart_set_fits_named_primitives():
    charts = fit_chart_set(BOX, primitives)
    mu = BOX.physical([0.4, 0.9])
    values = charts.evaluate(mu)
    ref = primitives(mu)
    assert set(values) == set(ref)
    for name in ref:
        assert values[name].shape == ref[name].shape
        np.testing.assert_allclose(values[name], ref[name], rtol=0, atol=1e-12)
        assert charts.residuals[name] < 1e-14
    # derivative dict: compare with central differences in the physical phi
    h = 1e-5 * BOX.half_width[1]
    dphi = charts.derivative(mu, 1)
    up = primitives(mu + [0, h])
    dn = primitives(mu - [0, h])
    for name in ref:
        fd = (up[name] - dn[name]) / (2 * h)
        assert np.max(np.abs(fd - dphi[name])) <= 1e-8 * np.max(np.abs(dphi[name]))


def test_bad_input_raises():
    with pytest.raises(AnalysisInputError, match="half_width"):
        ChartBox([0.0, 0.0], [0.1, -1.0])
    with pytest.raises(AnalysisInputError, match="stencil"):
        stencil(2, "star")
    with pytest.raises(AnalysisInputError, match="leading dimension"):
        fit_chart(BOX, np.zeros((6, 2, 2)))       # tensor needs 9 samples


def aero_primitives(mu):
    """A quadratic-in-(eps, phi) primitive set with n_q = 3, m = 4, n_w = 2."""
    e, p = BOX.normalize(mu)
    shapes = {"A1": (2, 2), "B1": (2, 4), "C1": (3, 2), "D1": (3, 4), "Ddot1": (3, 4),
              "Nq1": (4, 3), "Nv": (4, 3), "Ms": (3, 3), "Cs": (3, 3), "Ks": (3, 3)}
    rng = np.random.default_rng(21)
    out = {}
    for name, shape in shapes.items():
        c = 0.2 * rng.standard_normal((6,) + shape)
        out[name] = c[0] + c[1] * e + c[2] * p + c[3] * e * e + c[4] * e * p + c[5] * p * p
    out["Ms"] = out["Ms"] + 3 * np.eye(3)
    out["Ks"] = out["Ks"] + np.diag([4.0, 9.0, 16.0])
    out["A1"] = out["A1"] - 2 * np.eye(2)
    return out


def test_pencil_actions_and_eigenvalue_action_match_finite_differences():
    charts = fit_chart_set(BOX, aero_primitives)
    mu, U = BOX.physical([0.3, -0.6]), 1.7
    act = pencil_actions(charts, mu, U)

    def pencil(mu_, U_):
        pen = assemble(Primitives(**aero_primitives(mu_)), U_)
        return pen.E, pen.L
    E0, L0 = pencil(mu, U)
    np.testing.assert_allclose(act.E, E0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(act.L, L0, rtol=0, atol=1e-12)
    # products of quadratic primitives make the pencil quartic in mu: central
    # differences err by ~(h / width)^2 |L| ~ 1e-9 plus rounding
    # eps |L| width / h ~ 4e-9, against the 1e-8 relative bound below
    steps = [1e-5 * BOX.half_width[0], 1e-5 * BOX.half_width[1], 1e-5]
    for a, h in enumerate(steps):
        dmu = np.zeros(2)
        dU = 0.0
        if a < 2:
            dmu[a] = h
        else:
            dU = h
        Ep, Lp = pencil(mu + dmu, U + dU)
        Em, Lm = pencil(mu - dmu, U - dU)
        for fd, ana in (((Ep - Em) / (2 * h), act.dE[a]), ((Lp - Lm) / (2 * h), act.dL[a])):
            assert np.max(np.abs(fd - ana)) <= 1e-8 * max(np.max(np.abs(ana)), 1.0)

    lams, V = np.linalg.eig(np.linalg.solve(act.E, act.L))
    k = int(np.argmax(lams.imag))
    lam, v = lams[k], V[:, k]
    mus, Wl = np.linalg.eig(np.linalg.solve(act.E.T, act.L.T))
    w = Wl[:, int(np.argmin(np.abs(mus - np.conj(lam))))]
    dlam = eigenvalue_action(act, lam, v, w)

    def track(mu_, U_):
        E, L = pencil(mu_, U_)
        ls = np.linalg.eigvals(np.linalg.solve(E, L))
        return ls[np.argmin(np.abs(ls - lam))]
    steps = [1e-4 * BOX.half_width[0], 1e-4 * BOX.half_width[1], 1e-4]
    for a, h in enumerate(steps):
        dmu = np.zeros(2)
        dU = 0.0
        if a < 2:
            dmu[a] = h
        else:
            dU = h
        fd = (track(mu + dmu, U + dU) - track(mu - dmu, U - dU)) / (2 * h)
        # simple, well separated eigenvalue: central-difference error
        # h^2 |lam'''| + eps |lam| / h ~ 1e-9 relative
        assert abs(fd - dlam[a]) <= 1e-7 * abs(dlam[a])
