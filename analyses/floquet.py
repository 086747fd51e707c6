"""Floquet multipliers and exponents of a periodic orbit (Eq. 52, 84).

The monodromy matrix Xi(T) solves Xi' = Df(x_p(t)) Xi, Xi(0) = I over one
period (Eq. 52, :func:`analyses.orbits.integrate_variational`); its
eigenvalues are the Floquet multipliers rho_F. One multiplier is 1: the
flow direction f(x_p(0)) is mapped to itself. It is identified as the
multiplier minimizing ||Xi f0 - rho f0|| / ||f0||, which stays correct
when another multiplier is also close to 1 (Table 7 has 0.99997); without
f0 the multiplier closest to 1 is taken.

Exponents nu = log(rho) / T (Eq. 84). The logarithm is multivalued:
by default the principal branch, Im(nu) in (-pi/T, pi/T]; with reference
exponents (e.g. from the quotient linearization, or the previous point of
a continuation) each multiplier is paired with the reference whose
exp(nu_ref T) is nearest and given the branch nu + 2 pi i k / T nearest to
that reference.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from analyses.errors import AnalysisInputError
from analyses.orbits import integrate_variational

__all__ = ["FloquetResult", "floquet_from_monodromy", "floquet"]


@dataclass(frozen=True)
class FloquetResult:
    """Multipliers (n,) complex, exponents (n,) complex [1/time], the period
    and the index of the trivial multiplier in both arrays."""

    multipliers: np.ndarray
    exponents: np.ndarray
    period: float
    trivial_index: int

    @property
    def trivial_multiplier(self) -> complex:
        return complex(self.multipliers[self.trivial_index])

    @property
    def nontrivial(self) -> np.ndarray:
        """The other multipliers, (n-1,)."""
        return np.delete(self.multipliers, self.trivial_index)

    @property
    def largest_nontrivial_modulus(self) -> float:
        return float(np.max(np.abs(self.nontrivial)))


def floquet_from_monodromy(M, period: float, flow_direction=None,
                           reference_exponents=None) -> FloquetResult:
    """Multipliers and exponents of a monodromy matrix M (n, n).

    Parameters
    ----------
    M : (n, n) monodromy matrix.
    period : T > 0.
    flow_direction : (n,) f(x_p(0)), optional; identifies the trivial multiplier.
    reference_exponents : (n,) complex, optional; selects logarithm branches.
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[0]
    if M.shape != (n, n):
        raise AnalysisInputError(f"monodromy must be square, got shape {M.shape}")
    if not period > 0:
        raise AnalysisInputError(f"period must be positive, got {period}")
    rho = np.linalg.eigvals(M)
    if flow_direction is not None:
        f0 = np.asarray(flow_direction, dtype=float)
        Mf = M @ f0
        score = np.linalg.norm(Mf[None, :] - rho[:, None] * f0[None, :], axis=1)
    else:
        score = np.abs(rho - 1.0)
    trivial = int(np.argmin(score))
    with np.errstate(divide="ignore"):
        nu = np.log(rho.astype(complex)) / period
    if reference_exponents is not None:
        ref = np.asarray(reference_exponents, dtype=complex)
        if ref.shape != (n,):
            raise AnalysisInputError(f"reference_exponents must have shape ({n},), got {ref.shape}")
        cost = np.abs(np.exp(ref[None, :] * period) - rho[:, None])
        rows, cols = linear_sum_assignment(cost)
        k = np.round((ref[cols].imag - nu[rows].imag) * period / (2 * np.pi))
        nu[rows] = nu[rows] + 2j * np.pi * k / period
    return FloquetResult(rho, nu, float(period), trivial)


def floquet(f: Callable, x0, period: float, jac: Callable | None = None, *,
            reference_exponents=None, rtol: float = 1e-12,
            atol: float = 1e-14) -> FloquetResult:
    """Monodromy of the orbit through x0 (n,) with period T (Eq. 52) and its
    Floquet multipliers and exponents (Eq. 84)."""
    _, M = integrate_variational(f, x0, period, jac, rtol=rtol, atol=atol)
    return floquet_from_monodromy(M, period, np.asarray(f(np.asarray(x0, float))),
                                  reference_exponents)
