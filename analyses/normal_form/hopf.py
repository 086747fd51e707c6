"""Hopf and (1:2 resonant) double-Hopf normal forms of a descriptor system (Eq. 40-46, 81-82).

Coordinates and coefficients
----------------------------
Single Hopf: zeta = (zeta, conj zeta), x = K(zeta), and the cubic normal form

    zeta' = lam zeta + l zeta |zeta|^2.

Double Hopf: zeta = (zeta_L, conj zeta_L, zeta_H, conj zeta_H) (Sec. V B) and,
after the scaling z = zeta / rho, tau = omega0 t of Eq. (42),

    z_L' = lam_L/omega0 z_L + c conj(z_L) z_H + a_LL z_L |z_L|^2 + a_LH z_L |z_H|^2   (44a)
    z_H' = lam_H/omega0 z_H + d z_L^2         + a_HL z_H |z_L|^2 + a_HH z_H |z_H|^2   (44b)

with ' = d/dtau. Each reported coefficient is the dimensional monomial
coefficient N_{m,j} of zeta' = N(zeta) (d/dt, Eq. 41a) times
rho^(|m|-1) / omega0 (Eq. 43): c, d carry rho/omega0, the a's rho^2/omega0.
``resonance=None`` keeps only the four cubic saturation monomials (c = d = 0,
absent from ``coefficients``); ``resonance="1:2"`` also keeps conj(z_L) z_H
and z_L^2 (Eq. 44, App. F).

The values depend on the eigenvector gauge of :mod:`analyses.normal_form.gauge`
(|v| = 1, phase rule or Eq. 79, W^H E V = I) and on the homological gauge
W_R^H E K_m = 0 at every kept monomial (:mod:`analyses.normal_form.homological`).
See docs/normal-form.md for the combinations that do not depend on either.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analyses.errors import AnalysisInputError
from analyses.normal_form.gauge import check_pencil, hopf_pair
from analyses.normal_form.homological import (RESONANCE_TOL, CubicParameterization,
                                              cubic_parameterization)
from analyses.normal_form.multilinear import as_multilinear
from analyses.normal_form.quotient import polar_quotient

__all__ = [
    "DOUBLE_HOPF_TERMS",
    "HOPF_TERM",
    "RESONANCES",
    "HopfNormalForm",
    "DoubleHopfNormalForm",
    "hopf_normal_form",
    "double_hopf_normal_form",
]

# (equation index, monomial) of every named coefficient; coordinates
# (zeta_L, conj zeta_L, zeta_H, conj zeta_H).
DOUBLE_HOPF_TERMS = {
    "c": (0, (0, 1, 1, 0)),     # conj(z_L) z_H in the z_L equation
    "d": (2, (2, 0, 0, 0)),     # z_L^2 in the z_H equation
    "a_LL": (0, (2, 1, 0, 0)),  # z_L |z_L|^2
    "a_LH": (0, (1, 0, 1, 1)),  # z_L |z_H|^2
    "a_HL": (2, (1, 1, 1, 0)),  # z_H |z_L|^2
    "a_HH": (2, (0, 0, 2, 1)),  # z_H |z_H|^2
}
HOPF_TERM = (0, (2, 1))         # zeta |zeta|^2
RESONANCES = (None, "1:2")
_CONJ2, _CONJ4 = (1, 0), (1, 0, 3, 2)


class _Reduced:
    """Maps shared by the normal-form results (need ``manifold``, ``rho``, ``omega0``)."""

    manifold: CubicParameterization
    rho: float
    omega0: float

    def K(self, zeta) -> np.ndarray:
        """x = K(zeta), zeta (..., k) dimensional center coordinates -> (..., n) (Eq. 41a)."""
        return self.manifold.K(zeta)

    def N(self, zeta) -> np.ndarray:
        """zeta' = N(zeta), d/dt [1/s], (..., k) -> (..., k) (Eq. 41a)."""
        return self.manifold.N(zeta)

    def invariance_residual(self, zeta) -> np.ndarray:
        """Residual of Eq. (41b), (n,), O(|zeta|^4)."""
        return self.manifold.invariance_residual(zeta)

    def N_hat(self, z) -> np.ndarray:
        """Scaled field dz/dtau = N(rho z) / (rho omega0) (Eq. 42-44), (..., k) -> (..., k)."""
        return self.manifold.N(self.rho * np.asarray(z)) / (self.rho * self.omega0)

    def DN_hat(self, z) -> np.ndarray:
        """Jacobian (k, k) of N_hat at z (k,) (Eq. 52)."""
        return self.manifold.DN(self.rho * np.asarray(z)) / self.omega0

    def reconstruct(self, z) -> np.ndarray:
        """x = K(rho z) for scaled coordinates z (..., k) (Eq. 47-48)."""
        return self.manifold.K(self.rho * np.asarray(z))


@dataclass(frozen=True)
class HopfNormalForm(_Reduced):
    """z' = lam/omega0 z + coefficient z|z|^2, ' = d/dtau (Eq. 42-43 with one pair).

    Attributes
    ----------
    eigenvalue : lam = beta + i omega [1/s] found on the pencil.
    coefficient : l rho^2 / omega0, l the dimensional cubic coefficient [1/s].
    rho, omega0 : amplitude scale and reference frequency [rad/s] of Eq. (42).
    manifold : the cubic parameterization (V, W, K_m, N_m).
    """

    eigenvalue: complex
    coefficient: complex
    rho: float
    omega0: float
    manifold: CubicParameterization

    @property
    def first_lyapunov(self) -> float:
        """Re(l) / omega with dimensional l: Kuznetsov's l1 for |q| = 1, <p, q> = 1 [1/s]."""
        return self.manifold.coefficient(*HOPF_TERM).real / self.eigenvalue.imag


@dataclass(frozen=True)
class DoubleHopfNormalForm(_Reduced):
    """Eq. (44a-b) in scaled coordinates.

    Attributes
    ----------
    eigenvalues : (lam_L, lam_H) [1/s] found on the pencil.
    coefficients : {"c", "d", "a_LL", "a_LH", "a_HL", "a_HH"} scaled by Eq. (43)
        (no "c", "d" for resonance=None).
    resonance : None or "1:2".
    rho, omega0 : Eq. (42).
    manifold : the cubic parameterization.
    """

    eigenvalues: tuple
    coefficients: dict
    resonance: str | None
    rho: float
    omega0: float
    manifold: CubicParameterization

    @property
    def scaled_eigenvalues(self) -> tuple:
        """(lam_L, lam_H) / omega0 = beta_hat + i omega_hat."""
        return tuple(lam / self.omega0 for lam in self.eigenvalues)

    @property
    def detuning(self) -> float:
        """delta_hat = (omega_H - 2 omega_L) / omega0 (Eq. 38, 45)."""
        lam_L, lam_H = self.eigenvalues
        return (lam_H.imag - 2 * lam_L.imag) / self.omega0

    def quotient(self, r_L, r_H, psi):
        """(r_L', r_H', psi') of Eq. (46) with this normal form's coefficients."""
        bL, bH = (lam.real for lam in self.scaled_eigenvalues)
        return polar_quotient(self.coefficients, bL, bH, self.detuning, r_L, r_H, psi)


def hopf_normal_form(E, L, F2, F3, lam, *, rho: float = 1.0, omega0: float = 1.0,
                     reference=None, resonance_tol: float = RESONANCE_TOL) -> HopfNormalForm:
    """Cubic Hopf normal form zeta' = lam zeta + l zeta|zeta|^2 of E x' = L x + F2 + F3.

    Parameters
    ----------
    E, L : (n, n) real pencil (E may be singular).
    F2, F3 : symmetric multilinear maps: callables F2(x, y), F3(x, y, z)
        returning (n,), one-argument forms, dense tensors, or None.
    lam : eigenvalue guess [1/s].
    rho, omega0 : scaling of Eq. (42); defaults give the dimensional l.
    reference : optional (v_prev, w_prev) for the Eq. (79) phase.

    Returns
    -------
    HopfNormalForm with ``coefficient`` = l rho^2 / omega0.
    """
    E, L = check_pencil(E, L)
    rho, omega0 = _check_scales(rho, omega0)
    n = len(E)
    F2m, F3m = as_multilinear(F2, n, 2, "F2"), as_multilinear(F3, n, 3, "F3")
    lam_c, v, w = hopf_pair(E, L, lam, "lam", reference)
    V = np.column_stack([v, v.conj()])
    W = np.column_stack([w, w.conj()])
    kept = [HOPF_TERM, (1, (1, 2))]
    manifold = cubic_parameterization(E, L, F2m, F3m, V, W, [lam_c, lam_c.conjugate()], kept,
                                      conj=_CONJ2, resonance_tol=resonance_tol)
    l_dim = manifold.coefficient(*HOPF_TERM)
    return HopfNormalForm(lam_c, l_dim * rho**2 / omega0, rho, omega0, manifold)


def double_hopf_normal_form(E, L, F2, F3, lam_L, lam_H, resonance: str | None = "1:2", *,
                            rho: float = 1.0, omega0: float = 1.0, reference=None,
                            resonance_tol: float = RESONANCE_TOL) -> DoubleHopfNormalForm:
    """Double-Hopf normal form (Eq. 44a-b) of E x' = L x + F2(x, x) + F3(x, x, x) (Eq. 40).

    Parameters
    ----------
    E, L : (n, n) real pencil (E may be singular).
    F2, F3 : symmetric multilinear maps: callables F2(x, y), F3(x, y, z)
        returning (n,), one-argument forms (polarized), dense tensors
        (n, n, n) / (n, n, n, n) (symmetrized), or None.
    lam_L, lam_H : eigenvalue guesses of the low- and high-frequency pairs [1/s].
    resonance : "1:2" (keep conj(z_L) z_H and z_L^2) or None (non-resonant).
    rho, omega0 : amplitude scale and reference frequency [rad/s], Eq. (42).
    reference : optional ((v_L, w_L), (v_H, w_H)) preceding pairs for Eq. (79).
    resonance_tol : relative small-divisor threshold for non-kept monomials.

    Returns
    -------
    DoubleHopfNormalForm; ``coefficients`` scaled by Eq. (43).

    Raises
    ------
    AnalysisInputError
        Bad matrices, maps or scales; unknown resonance; the two guesses
        select the same pair; for "1:2", omega_H <= omega_L; a resonant
        monomial the policy does not keep.
    """
    if resonance not in RESONANCES:
        raise AnalysisInputError(f"resonance must be one of {RESONANCES}, got {resonance!r}")
    E, L = check_pencil(E, L)
    rho, omega0 = _check_scales(rho, omega0)
    n = len(E)
    F2m, F3m = as_multilinear(F2, n, 2, "F2"), as_multilinear(F3, n, 3, "F3")
    refs = (None, None) if reference is None else reference
    lamL, vL, wL = hopf_pair(E, L, lam_L, "lam_L", refs[0])
    lamH, vH, wH = hopf_pair(E, L, lam_H, "lam_H", refs[1])
    if abs(lamL - lamH) < 1e-9 * max(1.0, abs(lamL)):
        raise AnalysisInputError(f"lam_L={lam_L} and lam_H={lam_H} select the same eigenvalue "
                                 f"{lamL:.6g}")
    if resonance == "1:2" and lamH.imag <= lamL.imag:
        raise AnalysisInputError(f"resonance '1:2' needs omega_H > omega_L, got {lamL.imag:.6g}, "
                                 f"{lamH.imag:.6g}")
    V = np.column_stack([vL, vL.conj(), vH, vH.conj()])
    W = np.column_stack([wL, wL.conj(), wH, wH.conj()])
    lam = np.array([lamL, lamL.conjugate(), lamH, lamH.conjugate()])
    names = [k for k in DOUBLE_HOPF_TERMS if resonance or k not in ("c", "d")]
    kept = [DOUBLE_HOPF_TERMS[k] for k in names]
    kept += [(_CONJ4[j], tuple(m[_CONJ4[i]] for i in range(4))) for j, m in kept]
    manifold = cubic_parameterization(E, L, F2m, F3m, V, W, lam, kept, conj=_CONJ4,
                                      resonance_tol=resonance_tol)
    coefficients = {}
    for k in names:
        j, m = DOUBLE_HOPF_TERMS[k]
        coefficients[k] = manifold.coefficient(j, m) * rho ** (sum(m) - 1) / omega0
    return DoubleHopfNormalForm((lamL, lamH), coefficients, resonance, rho, omega0, manifold)


def _check_scales(rho, omega0) -> tuple[float, float]:
    for name, value in (("rho", rho), ("omega0", omega0)):
        if not (np.isfinite(value) and np.isreal(value) and value > 0):
            raise AnalysisInputError(f"{name} must be a positive finite number, got {value}")
    return float(rho), float(omega0)
