"""Eigenvalue derivatives of the descriptor pencil (Eq. 37) and neutral-branch tangents (Eq. 31).

For a simple eigenvalue with L v = lam E v, w^H L = lam w^H E (Eq. 22),

    d lam / d mu = w^H (dL - lam dE) v / (w^H E v)          (Eq. 37)

(the denominator is 1 under Eq. 22 and is kept so that any scaling works).
The speed action uses the exact U and U^2 factors (Eq. 19-21,
:func:`analyses.descriptor.speed_derivative`); a primitive perturbation dP
acts through the product rule (:func:`analyses.descriptor.primitive_derivative`).
At a neutral point Re lam_j(V_j0, mu) = 0 with g_j = Re lam_j, the branch
tangent and frequency action are (equation after Eq. 31)

    dV_j0/dmu = -(d_mu g_j) / (d_V g_j),
    d omega_j0/dmu = d_mu Im lam_j + d_V Im lam_j * dV_j0/dmu.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from analyses.descriptor import Primitives, assemble, primitive_derivative, speed_derivative
from analyses.errors import AnalysisInputError

__all__ = [
    "eigenvalue_derivative",
    "dlambda_dspeed",
    "dlambda_dprimitive",
    "branch_tangent",
    "neutral_tangent",
]


def eigenvalue_derivative(E: np.ndarray, lam, v: np.ndarray, w: np.ndarray,
                          dE: np.ndarray, dL: np.ndarray) -> np.ndarray:
    """Eq. (37) for eigenpairs (lam (k,), v (n, k), w (n, k)) or a single pair (v, w (n,)).

    Returns dlam (k,) or a scalar, in [1/s] per unit of the parameter.
    """
    lam = np.asarray(lam)
    num = np.sum(np.conj(w) * (dL @ v - lam * (dE @ v)), axis=0)
    den = np.sum(np.conj(w) * (E @ v), axis=0)
    if np.any(den == 0):
        raise AnalysisInputError("w^H E v = 0: eigenvalue is not simple, Eq. (37) does not apply")
    return num / den


def dlambda_dspeed(prims: Primitives, U: float, lam, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Analytic d lam / dU [1/s per m/s] from the exact speed factors (Eq. 19-21, 37)."""
    dE, dL = speed_derivative(prims, U)
    return eigenvalue_derivative(assemble(prims, U).E, lam, v, w, dE, dL)


def dlambda_dprimitive(prims: Primitives, U: float, lam, v: np.ndarray, w: np.ndarray,
                       dP: Mapping[str, np.ndarray]) -> np.ndarray:
    """d lam / d mu for primitive derivatives dP = {name: dP/dmu} at fixed speed U (Eq. 37)."""
    dE, dL = primitive_derivative(prims, U, dP)
    return eigenvalue_derivative(assemble(prims, U).E, lam, v, w, dE, dL)


def branch_tangent(dlam_dmu, dlam_dU) -> tuple[np.ndarray, np.ndarray]:
    """Neutral-speed tangent dV_j0/dmu and frequency action d omega_j0/dmu (after Eq. 31).

    Parameters
    ----------
    dlam_dmu : d lam / d mu at the neutral point (complex, scalar or array).
    dlam_dU : d lam / dU at the neutral point; Re must be nonzero (transversal crossing).
    """
    dlam_dmu, dlam_dU = np.asarray(dlam_dmu), np.asarray(dlam_dU)
    if np.any(dlam_dU.real == 0):
        raise AnalysisInputError("d Re(lam)/dU = 0 at the neutral point: crossing is not transversal")
    dV = -dlam_dmu.real / dlam_dU.real
    domega = dlam_dmu.imag + dlam_dU.imag * dV
    return dV, domega


def neutral_tangent(prims: Primitives, U0: float, lam, v: np.ndarray, w: np.ndarray,
                    dP: Mapping[str, np.ndarray]) -> tuple[float, float]:
    """Branch tangent at a neutral pair (U0 [m/s], lam, v, w) for primitive action dP.

    Returns (dV_j0/dmu [m/s per unit mu], d omega_j0/dmu [rad/s per unit mu]).
    """
    dV, dw = branch_tangent(dlambda_dprimitive(prims, U0, lam, v, w, dP),
                            dlambda_dspeed(prims, U0, lam, v, w))
    return float(dV), float(dw)
