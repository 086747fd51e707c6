"""Stuart-Landau oscillator z' = (a + i w) z + l z |z|^2, Re l < 0, as test fixture.

Limit cycle: radius r* = sqrt(-a / Re l), angular speed w + Im l r*^2, so the
period is T = 2 pi / (w + Im l a / (-Re l)). The radial equation
r' = a r + Re l r^3 linearizes at r* to a + 3 Re l r*^2 = -2a, so the
nontrivial Floquet multiplier of the planar system is exp(-2 a T).

The embedded variant adds a stable state s' = lam_s s + c (|z|^2 - r*^2),
which vanishes on the cycle; z does not depend on s, so the variational
equation is block triangular and the extra multiplier is exp(lam_s T).
A fixed random invertible map u = P [x, y, s] hides the structure.
"""
import numpy as np

A, W, LC = 0.3, 1.0, -1.0 + 0.5j
R_STAR = np.sqrt(-A / LC.real)
PERIOD = 2 * np.pi / (W + LC.imag * A / (-LC.real))
LAM_S, COUPLING = -0.7, 0.9


def planar(x):
    z = x[0] + 1j * x[1]
    dz = (A + 1j * W) * z + LC * z * abs(z) ** 2
    return np.array([dz.real, dz.imag])


def planar_jac(x):
    X, Y = x
    r2 = X * X + Y * Y
    lr, li = LC.real, LC.imag
    # d/d(X, Y) of Re and Im of (A + i W) z + LC z |z|^2, z = X + i Y
    return np.array([
        [A + lr * r2 + 2 * lr * X * X - 2 * li * X * Y,
         -(W + li * r2) + 2 * lr * X * Y - 2 * li * Y * Y],
        [W + li * r2 + 2 * li * X * X + 2 * lr * X * Y,
         A + lr * r2 + 2 * li * X * Y + 2 * lr * Y * Y]])


P = np.array([[1.0, 0.3, -0.2], [0.1, 0.8, 0.4], [-0.5, 0.2, 1.1]])
P_INV = np.linalg.inv(P)


def embedded_raw(x):
    s = x[2]
    ds = LAM_S * s + COUPLING * (x[0] ** 2 + x[1] ** 2 - R_STAR ** 2)
    return np.r_[planar(x[:2]), ds]


def embedded_raw_jac(x):
    J = np.zeros((3, 3))
    J[:2, :2] = planar_jac(x[:2])
    J[2] = [2 * COUPLING * x[0], 2 * COUPLING * x[1], LAM_S]
    return J


def embedded(u):
    return P @ embedded_raw(P_INV @ u)


def embedded_jac(u):
    return P @ embedded_raw_jac(P_INV @ u) @ P_INV
