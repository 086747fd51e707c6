"""Integration helpers: polynomial descriptor systems with closed-form
solutions, normal-form reconstruction x = K(rho z(omega0 t)) (Eq. 47-48),
and the error measures of Eq. (49)."""
import numpy as np
import pytest

from analyses.continuation import fd_jacobian
from analyses.errors import AnalysisInputError
from analyses.orbits import (DescriptorField, integrate_descriptor, normal_form_trajectory,
                             reconstruct, reconstruction_errors)

RNG = np.random.default_rng(4)
T_MAP = RNG.standard_normal((3, 3)) + 3 * np.eye(3)
T_INV = np.linalg.inv(T_MAP)
E = RNG.standard_normal((3, 3)) + 4 * np.eye(3)
LAM = np.diag([0.0, -1.0, -0.5])
L = E @ T_MAP @ LAM @ T_INV


# In y = T^-1 x the system decouples into y1' = -y1^3, y2' = -y2 + y2^2,
# y3' = -y3 / 2, each with a closed-form solution. Multiplying by E T gives
# E x' = L x + F2(x, x) + F3(x, x, x) with symmetric F2, F3.
def F2(a, b):
    ya, yb = T_INV @ a, T_INV @ b
    return E @ T_MAP @ np.array([0.0, ya[1] * yb[1], 0.0])


def F3(a, b, c):
    ya, yb, yc = T_INV @ a, T_INV @ b, T_INV @ c
    return E @ T_MAP @ np.array([-ya[0] * yb[0] * yc[0], 0.0, 0.0])


def exact(t, y0):
    y1 = y0[0] / np.sqrt(1 + 2 * y0[0] ** 2 * t)
    y2 = 1.0 / (1.0 + (1.0 / y0[1] - 1.0) * np.exp(t))
    y3 = y0[2] * np.exp(-0.5 * t)
    return (T_MAP @ np.array([y1, y2, y3])).T


@pytest.mark.parametrize("method", ["DOP853", "Radau"])
def test_descriptor_integration_matches_closed_form(method):
    y0 = np.array([0.8, 0.4, -0.6])
    t = np.linspace(0.0, 6.0, 25)
    kw = {"rtol": 1e-11, "atol": 1e-13} if method == "DOP853" else {"rtol": 1e-10, "atol": 1e-12}
    traj = integrate_descriptor(E, L, F2, F3, T_MAP @ y0, (0.0, 6.0), t, method=method, **kw)
    # global error ~ tolerance times a modest growth factor (all modes decay)
    tol = 1e-9 if method == "DOP853" else 1e-8
    np.testing.assert_allclose(traj.x, exact(t, y0), rtol=0, atol=tol)


def test_descriptor_jacobian_matches_central_differences():
    field = DescriptorField(E, L, F2, F3)
    x = np.array([0.3, -0.7, 0.5])
    # central differences of a cubic: truncation h^2 |f'''| ~ 1e-10, rounding ~1e-11
    np.testing.assert_allclose(field.jacobian(x), fd_jacobian(field, x), rtol=0, atol=1e-8)


def test_normal_form_reconstruction_composition():
    # z' = i z in tau = omega0 t: z(t) = z0 exp(i omega0 t); K quadratic in
    # (zeta, conj zeta) with zeta = rho z (Eq. 47, 83)
    omega0, rho, z0 = 3.0, 0.02, np.array([0.6 - 0.3j])

    def K(zeta):
        a = zeta[0]
        return np.array([a + np.conj(a), 1j * (a - np.conj(a)), 5.0 * a * np.conj(a) + a ** 2])
    t = np.linspace(0.0, 4.0, 41)
    traj = normal_form_trajectory(lambda z: 1j * z, z0, t, omega0)
    C = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 2.0]])
    y = reconstruct(K, traj.x, rho, C=C)
    ref = np.array([C @ K(rho * z0 * np.exp(1j * omega0 * tk)) for tk in t])
    # rtol 1e-11 on |z| = O(1) over 12 rad of phase: ~1e-10 phase error, times rho
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-11)
    np.testing.assert_allclose(traj.t, t)
    x0 = reconstruct(K, z0, rho)                 # Eq. (48): the mapped initial state
    np.testing.assert_allclose(x0, K(rho * z0), rtol=0, atol=1e-16)


def test_reconstruction_errors_eq49():
    y_ref = np.array([[3.0, 1.0], [4.0, 1.0]])
    y_nf = y_ref + np.array([[0.0, 0.1], [1.0, -0.1]])
    err = reconstruction_errors(y_ref, y_nf)
    # column 0: 100 * 1 / 5 = 20 %, column 1: 100 * sqrt(0.02) / sqrt(2) = 10 %
    np.testing.assert_allclose(err.e2_percent, [20.0, 10.0], rtol=1e-14)
    np.testing.assert_allclose(err.e_inf, [1.0, 0.1], rtol=1e-14)


def test_bad_input_raises():
    with pytest.raises(AnalysisInputError, match="singular"):
        DescriptorField(np.diag([1.0, 0.0]), np.eye(2))
    with pytest.raises(AnalysisInputError, match="shape"):
        reconstruction_errors(np.ones((3, 2)), np.ones((3, 1)))
    with pytest.raises(AnalysisInputError, match="method"):
        integrate_descriptor(np.eye(2), np.eye(2), None, None, [1.0, 0.0], (0, 1), method="Euler")
