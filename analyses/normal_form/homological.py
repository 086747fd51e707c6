"""Cubic parameterization of a center manifold from the homological equations (Eq. 41, 81-82).

For E x' = L x + F2(x, x) + F3(x, x, x) (Eq. 40) and critical right/left
bases V_c, W_c (n, k) with W_c^H E V_c = I, L V_c = E V_c diag(lam), seek

    x = K(zeta) = V_c zeta + sum_{|m|=2,3} K_m zeta^m,
    zeta' = N(zeta) = diag(lam) zeta + sum_{|m|=2,3} N_m zeta^m          (Eq. 41a, 81)

satisfying E DK(zeta) N(zeta) = L K + F2(K, K) + F3(K, K, K) + O(|zeta|^4)
(Eq. 41b). Collecting the monomial zeta^m gives (Eq. 82)

    [L - (m . lam) E] K_m = E V_c N_m - H_m,
    H_2 = F2(V zeta, V zeta)_m,
    H_3 = [2 F2(V zeta, K_2) + F3(V zeta, V zeta, V zeta) - E DK_2 N_2]_m.

A resonance policy ``kept`` names the pairs (j, m) whose N_{m,j} is retained;
all other N_{m,j} are zero. For each m, with R = {j : (j, m) kept}, the
bordered system

    [ L - (m.lam) E   -E V_R ] [K_m]   [-H_m]
    [   W_R^H E          0   ] [N_R] = [  0 ]

is solved. The border fixes the gauge W_R^H E K_m = 0 (K_m has no component
along the retained critical directions), and the first row premultiplied by
w_j^H gives N_{m,j} = w_j^H H_m for j in R, whatever the detuning m.lam -
lam_j. The bordered matrix is nonsingular even when L - (m.lam) E is exactly
singular (exact resonance), because W_R^H E V_R = I. A monomial resonant with
a mode whose term is *not* kept makes the system singular; it is detected
from the divisor |m.lam - lam_j| and reported.

With conjugate pairs (``conj`` maps each coordinate to its conjugate
partner), only one of each pair of conjugate monomials is solved; the other
is its complex conjugate, so K is real on conjugate-symmetric zeta.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from analyses.errors import AnalysisInputError
from analyses.normal_form.multilinear import SymmetricMultilinear
from analyses.normal_form.polynomial import (Monomial, Poly, derivative_along, monomial_gradients,
                                              monomial_values, monomials, multilinear_of_polys,
                                              unit)

__all__ = ["RESONANCE_TOL", "SINGULAR_RCOND", "CubicParameterization", "cubic_parameterization"]

# A divisor |m.lam - lam_j| below RESONANCE_TOL * max|lam| at a monomial whose
# term is not kept is an exact resonance (the solve would be singular or
# meaningless); the default sits far above rounding (~1e-15) and far below any
# detuning a user would call non-resonant.
RESONANCE_TOL = 1e-8
# Reciprocal condition number below which a bordered homological matrix is
# singular to working precision (then K_m would carry no correct digits).
SINGULAR_RCOND = 1e-13


@dataclass(frozen=True)
class CubicParameterization:
    """K(zeta), N(zeta) through cubic order and the invariance residual (Eq. 41).

    Attributes
    ----------
    E, L : (n, n) pencil of Eq. (40).
    F2, F3 : symmetric multilinear maps on C^n.
    V, W : (n, k) critical right/left bases, W^H E V = I.
    lam : (k,) critical eigenvalues [1/s].
    K_coeffs : {m: (n,)} monomial coefficients of K, degrees 1-3.
    N_coeffs : {m: (k,)} monomial coefficients of N, degrees 1-3.
    kept : frozenset of (j, m) retained in N (besides the linear part).
    """

    E: np.ndarray
    L: np.ndarray
    F2: SymmetricMultilinear
    F3: SymmetricMultilinear
    V: np.ndarray
    W: np.ndarray
    lam: np.ndarray
    K_coeffs: dict
    N_coeffs: dict
    kept: frozenset
    _exps: np.ndarray = field(init=False, repr=False)
    _Kmat: np.ndarray = field(init=False, repr=False)
    _Nmat: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        exps = sorted(set(self.K_coeffs) | set(self.N_coeffs))
        k, n = self.V.shape[1], self.V.shape[0]
        zero_n, zero_k = np.zeros(n, complex), np.zeros(k, complex)
        object.__setattr__(self, "_exps", np.array(exps, dtype=int))
        object.__setattr__(self, "_Kmat", np.array([self.K_coeffs.get(m, zero_n) for m in exps]))
        object.__setattr__(self, "_Nmat", np.array([self.N_coeffs.get(m, zero_k) for m in exps]))

    def _zeta(self, zeta, single: bool = False) -> np.ndarray:
        zeta = np.asarray(zeta, dtype=complex)
        k = len(self.lam)
        if zeta.ndim == 0 or zeta.shape[-1] != k or (single and zeta.ndim != 1):
            shape = f"({k},)" if single else f"(..., {k})"
            raise AnalysisInputError(f"zeta must have shape {shape}, got {zeta.shape}")
        return zeta

    def coefficient(self, j: int, m: Monomial) -> complex:
        """N_{m,j}: coefficient of zeta^m in the equation of zeta_j (0 if absent)."""
        return complex(self.N_coeffs.get(tuple(m), np.zeros(len(self.lam)))[j])

    def K(self, zeta) -> np.ndarray:
        """x = K(zeta): zeta (..., k) complex -> x (..., n) (Eq. 41a)."""
        return monomial_values(self._exps, self._zeta(zeta)) @ self._Kmat

    def N(self, zeta) -> np.ndarray:
        """zeta' = N(zeta) [1/s units of zeta]: (..., k) -> (..., k) (Eq. 41a)."""
        return monomial_values(self._exps, self._zeta(zeta)) @ self._Nmat

    def DK(self, zeta) -> np.ndarray:
        """Jacobian dK/dzeta (n, k) at zeta (k,)."""
        return self._Kmat.T @ monomial_gradients(self._exps, self._zeta(zeta, single=True))

    def DN(self, zeta) -> np.ndarray:
        """Jacobian dN/dzeta (k, k) at zeta (k,) (the variational field of Eq. 52)."""
        return self._Nmat.T @ monomial_gradients(self._exps, self._zeta(zeta, single=True))

    def invariance_residual(self, zeta) -> np.ndarray:
        """E DK(zeta) N(zeta) - L K - F2(K, K) - F3(K, K, K) (Eq. 41b), (n,) for zeta (k,).

        O(|zeta|^4) by construction.
        """
        zeta = self._zeta(zeta, single=True)
        x = self.K(zeta)
        return (self.E @ (self.DK(zeta) @ self.N(zeta)) - self.L @ x
                - self.F2(x, x) - self.F3(x, x, x))


def cubic_parameterization(E, L, F2: SymmetricMultilinear, F3: SymmetricMultilinear,
                           V, W, lam, kept, conj=None,
                           resonance_tol: float = RESONANCE_TOL) -> CubicParameterization:
    """Solve the homological equations (Eq. 82) through cubic order.

    Parameters
    ----------
    E, L : (n, n) real pencil.
    F2, F3 : :class:`SymmetricMultilinear` maps (see ``as_multilinear``).
    V, W : (n, k) complex critical right/left bases with W^H E V = I.
    lam : (k,) critical eigenvalues, L V = E V diag(lam).
    kept : iterable of (j, m): keep the monomial zeta^m (|m| = 2 or 3) in the
        equation of zeta_j.
    conj : optional (k,) index map of conjugate partners (V[:, conj[i]] =
        conj(V[:, i])); enables the conjugate shortcut.
    resonance_tol : relative divisor below which a non-kept term is resonant.

    Raises
    ------
    AnalysisInputError
        A non-kept monomial is resonant, a noncritical eigenvalue equals
        m.lam, or ``kept`` is not closed under conjugation.
    """
    E, L, V, W = (np.asarray(a) for a in (E, L, V, W))
    lam = np.asarray(lam, dtype=complex)
    k = len(lam)
    kept = frozenset((int(j), tuple(int(e) for e in m)) for j, m in kept)
    if conj is not None:
        conj = [int(c) for c in conj]
        if {(conj[j], _conj_mono(m, conj)) for j, m in kept} != set(kept):
            raise AnalysisInputError("kept resonance set is not closed under conjugation")

    K1: Poly = {unit(k, i): V[:, i].astype(complex) for i in range(k)}
    N1: Poly = {unit(k, i): lam[i] * np.eye(k, dtype=complex)[i] for i in range(k)}
    K_all, N_all = dict(K1), dict(N1)
    scale = float(np.max(np.abs(lam)))

    K2: Poly = {}
    N2: Poly = {}
    for degree in (2, 3):
        if degree == 2:
            H = multilinear_of_polys(F2, [K1, K1], 2)
        else:
            H = _add(_scaled(multilinear_of_polys(F2, [K1, K2], 3), 2.0),
                     multilinear_of_polys(F3, [K1, K1, K1], 3))
            H = _add(H, _scaled({m: E @ v for m, v in derivative_along(K2, N2, 3).items()}, -1.0))
        Kd: Poly = {}
        Nd: Poly = {}
        for m in monomials(k, degree):
            if conj is not None and _conj_mono(m, conj) in Kd:
                mc = _conj_mono(m, conj)
                Kd[m] = np.conj(Kd[mc])
                if mc in Nd:
                    Nd[m] = np.conj(Nd[mc])[conj]
                continue
            R = sorted(j for j in range(k) if (j, m) in kept)
            mu = complex(np.dot(m, lam))
            for j in set(range(k)) - set(R):
                if abs(mu - lam[j]) < resonance_tol * scale:
                    raise AnalysisInputError(
                        f"monomial {m} is resonant with eigenvalue {j} (|m.lam - lam_j| = "
                        f"{abs(mu - lam[j]):.2e}) but not kept; choose a resonance policy "
                        "keeping it")
            h = H.get(m, np.zeros(len(E), complex))
            Kd[m], nR = _bordered_solve(E, L, mu, V[:, R], W[:, R], h, m)
            if R:
                Nd[m] = np.zeros(k, complex)
                Nd[m][R] = nR
        K_all.update(Kd)
        N_all.update(Nd)
        if degree == 2:
            K2, N2 = Kd, Nd
    return CubicParameterization(E, L, F2, F3, V, W, lam, K_all, N_all, kept)


def _bordered_solve(E, L, mu, VR, WR, h, m):
    A = L - mu * E
    r = VR.shape[1]
    if r == 0:
        M, rhs = A, -h
    else:
        # Scale the border to the size of A so the bordered matrix is well balanced.
        s = np.linalg.norm(A, 1) / max(np.linalg.norm(E @ VR, 1), 1e-300)
        M = np.block([[A, -s * (E @ VR)], [s * (WR.conj().T @ E), np.zeros((r, r))]])
        rhs = np.concatenate([-h, np.zeros(r)])
    if not np.all(np.isfinite(M)) or not np.all(np.isfinite(rhs)):
        raise AnalysisInputError(f"homological system at monomial {m} is not finite")
    with warnings.catch_warnings():   # an exactly singular factor is reported below
        warnings.simplefilter("ignore", sla.LinAlgWarning)
        lu, piv = sla.lu_factor(M, check_finite=False)
    gecon = sla.get_lapack_funcs("gecon", (lu,))
    rcond, _ = gecon(lu, np.linalg.norm(M, 1))
    if rcond < SINGULAR_RCOND:
        raise AnalysisInputError(f"homological matrix at monomial {m} is singular "
                                 f"(rcond {rcond:.1e}): "
                                 f"m.lam = {mu:.6g} is an eigenvalue of the pencil outside the "
                                 "critical set")
    sol = sla.lu_solve((lu, piv), rhs)
    n = len(h)
    return sol[:n], (s * sol[n:] if r else np.zeros(0, complex))


def _conj_mono(m: Monomial, conj) -> Monomial:
    out = [0] * len(m)
    for i, e in enumerate(m):
        out[conj[i]] = e
    return tuple(out)


def _add(a: Poly, b: Poly) -> Poly:
    out = {m: v.copy() for m, v in a.items()}
    for m, v in b.items():
        out[m] = out[m] + v if m in out else v.copy()
    return out


def _scaled(a: Poly, c: complex) -> Poly:
    return {m: c * v for m, v in a.items()}
