"""Monodromy and Floquet multipliers/exponents (Eq. 52, 84) against the
analytic Stuart-Landau spectrum {1, exp(-2aT), exp(lam_s T)} and against
constructed monodromy matrices."""
import numpy as np
import pytest

from analyses.errors import AnalysisInputError
from analyses.floquet import floquet, floquet_from_monodromy
from analyses.shooting import shoot_periodic
import _stuart_landau as sl  # fixture module beside the tests (rootdir import mode)

# Variational equations at rtol 1e-12: multipliers accurate to ~1e-11; with
# central-difference Jacobians (relative error ~eps^(2/3)) ~1e-10.
TRIVIAL_TOL = 1e-8


@pytest.mark.parametrize("jac", [sl.planar_jac, None], ids=["analytic", "central-fd"])
def test_planar_multipliers_on_analytic_orbit(jac):
    # the exact orbit point and period, independent of shooting
    res = floquet(sl.planar, [sl.R_STAR, 0.0], sl.PERIOD, jac)
    assert abs(res.trivial_multiplier - 1.0) < TRIVIAL_TOL
    (other,) = res.nontrivial
    assert abs(other - np.exp(-2 * sl.A * sl.PERIOD)) < 1e-9
    exps = np.delete(res.exponents, res.trivial_index)
    assert abs(exps[0] - (-2 * sl.A)) < 1e-8   # Eq. (84), principal branch


def test_multipliers_of_shot_embedded_orbit():
    guess = sl.P @ np.array([1.1 * sl.R_STAR, -0.2, 0.1])
    orbit = shoot_periodic(sl.embedded, guess, 0.95 * sl.PERIOD, sl.embedded_jac)
    res = floquet_from_monodromy(orbit.monodromy, orbit.period, sl.embedded(orbit.x0))
    assert abs(res.trivial_multiplier - 1.0) < TRIVIAL_TOL
    ref = np.sort([np.exp(-2 * sl.A * sl.PERIOD), np.exp(sl.LAM_S * sl.PERIOD)])
    np.testing.assert_allclose(np.sort(res.nontrivial.real), ref, atol=1e-9)
    assert np.max(np.abs(res.nontrivial.imag)) < 1e-9
    assert res.largest_nontrivial_modulus == pytest.approx(ref[-1], abs=1e-9)


def _monodromy(rho, seed=2):
    S = np.random.default_rng(seed).standard_normal((len(rho), len(rho))) + 2 * np.eye(len(rho))
    D = np.diag(rho)
    if np.iscomplexobj(rho):   # real block for a conjugate pair in positions 1, 2
        r = rho[1]
        D = np.diag(np.r_[rho[0].real, 0, 0, rho[3:].real]).astype(float)
        D[1:3, 1:3] = [[r.real, -r.imag], [r.imag, r.real]]
    return S @ D @ np.linalg.inv(S), S


def test_trivial_multiplier_found_by_flow_direction():
    # computed trivial multiplier 1 + 2e-5 (e.g. integration error) beside a
    # genuine 0.99999: "closest to 1" would pick the wrong one, the flow
    # direction M f0 = f0 picks the right one.
    M, S = _monodromy(np.array([1.0 + 2e-5, 0.99999, 0.5]))
    res = floquet_from_monodromy(M, 2.0, flow_direction=S[:, 0])
    assert res.trivial_multiplier == pytest.approx(1.0 + 2e-5, abs=1e-12)
    closest = floquet_from_monodromy(M, 2.0)
    assert closest.trivial_multiplier == pytest.approx(0.99999, abs=1e-12)


def test_exponent_branches():
    T = 2.0
    sigma, theta = -0.1, 2.4          # theta T = 4.8 > pi: outside the principal strip
    nu = sigma + 1j * theta
    rho = np.array([1.0, np.exp(nu * T), np.exp(np.conj(nu) * T), np.exp(-0.3 * T)])
    M, S = _monodromy(rho)
    res = floquet_from_monodromy(M, T, flow_direction=S[:, 0])
    pair = res.exponents[np.abs(res.exponents.imag) > 1e-6]
    # principal branch: Im nu in (-pi/T, pi/T], i.e. theta - 2 pi / T
    np.testing.assert_allclose(np.sort(np.abs(pair.imag)), [2 * np.pi / T - theta] * 2, atol=1e-12)
    np.testing.assert_allclose(pair.real, [sigma, sigma], atol=1e-12)
    ref = np.array([0.0, nu, np.conj(nu), -0.3])
    matched = floquet_from_monodromy(M, T, S[:, 0], reference_exponents=ref)
    np.testing.assert_allclose(np.sort_complex(matched.exponents), np.sort_complex(ref), atol=1e-12)


def test_bad_input_raises():
    with pytest.raises(AnalysisInputError, match="square"):
        floquet_from_monodromy(np.ones((2, 3)), 1.0)
    with pytest.raises(AnalysisInputError, match="period"):
        floquet_from_monodromy(np.eye(2), 0.0)
