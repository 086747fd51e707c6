"""The two critical pairs L and H of a descriptor pencil (paper Sec. IV A, V A, Eq. 22, 38).

Given the pencil (E, L) of one configuration and speed, and reference
eigenvalues of the two continued branches (from the flutter map's labels, a
flutter study, or the previous continuation step), :func:`critical_pairs`
solves the whole pencil (``analyses.eigen.eig_dense``, Eq. 22 normalization
W^H E V = I) and picks, for each branch, the upper-half-plane eigenvalue
nearest its reference. The rest of the spectrum is kept for the
nondegeneracy checks of Table 4: both pairs simple (their distance to every
other eigenvalue) and the largest real part of the remaining spectrum.

The conditions of Eq. (38), in units of omega_0:

    F = [beta_L / omega_0, beta_H / omega_0, Delta_12],
    Delta_12 = (omega_H - 2 omega_L) / omega_0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from analyses.eigen import eig_dense
from zfold_mbs.errors import SolverError

__all__ = ["BRANCHES", "FOLLOW_TOL", "CriticalPairs", "DoubleHopfError", "critical_pairs", "follows"]

BRANCHES = ("L", "H")
class DoubleHopfError(SolverError):
    """Internal failure of the double-Hopf analysis (branches lost, Newton not converged); one line."""


FOLLOW_TOL = 0.02   # largest move |lam_new - lam_ref| / omega_0 that updates a followed reference


@dataclass(frozen=True, eq=False)
class CriticalPairs:
    """L and H eigenpairs of one pencil, normalized by Eq. (22).

    Attributes
    ----------
    eigenvalues : {'L', 'H'} -> complex        lam = beta + i omega [1/s], omega > 0
    right, left : {'L', 'H'} -> (n,) complex    w^H E v = 1, right vector unit 2-norm
    others : (m,) complex                       every other finite eigenvalue of the pencil
    omega0 : float                              reference frequency [rad/s]
    """

    eigenvalues: Mapping[str, complex]
    right: Mapping[str, np.ndarray]
    left: Mapping[str, np.ndarray]
    others: np.ndarray
    omega0: float

    @property
    def conditions(self) -> np.ndarray:
        """Eq. (38): [beta_L, beta_H, omega_H - 2 omega_L] / omega_0, shape (3,)."""
        lL, lH = self.eigenvalues["L"], self.eigenvalues["H"]
        return np.array([lL.real, lH.real, lH.imag - 2.0 * lL.imag]) / self.omega0

    @property
    def separation(self) -> float:
        """Smallest |lam_j - lam_k| / omega_0 between L or H and any other eigenvalue (both pairs
        and their conjugates included): > 0 means both pairs are simple."""
        lams = [self.eigenvalues[b] for b in BRANCHES]
        pool = np.concatenate([self.others, np.conj(lams), lams])
        dist = [np.min(np.abs(np.delete(pool, len(self.others) + 2 + i) - lam)) for i, lam in enumerate(lams)]
        return float(min(dist)) / self.omega0

    @property
    def spectral_gap(self) -> float:
        """Largest real part of the remaining spectrum over omega_0 (negative: separated from the axis)."""
        return float(np.max(self.others.real)) / self.omega0 if self.others.size else -np.inf


def critical_pairs(E: np.ndarray, L: np.ndarray, reference: Mapping[str, complex], omega0: float) -> CriticalPairs:
    """Pick the L and H pairs of the pencil nearest their reference eigenvalues.

    Parameters
    ----------
    E, L : (n, n) descriptor pencil (Eq. 21).
    reference : {'L': lam_L, 'H': lam_H} [1/s], upper half plane.
    omega0 : reference frequency [rad/s].

    Raises DoubleHopfError if both references pick the same eigenvalue.
    """
    res = eig_dense(E, L)
    lam = res.eigenvalues
    upper = np.flatnonzero(lam.imag > 0)
    picked = {}
    for b in BRANCHES:
        ref = complex(reference[b])
        picked[b] = int(upper[np.argmin(np.abs(lam[upper] - ref))])
    if picked["L"] == picked["H"]:
        raise DoubleHopfError(f"critical pairs: L and H references {reference['L']:.4g}, {reference['H']:.4g} "
                         "select the same eigenvalue")
    conj = {int(np.argmin(np.abs(lam - np.conj(lam[k])))) for k in picked.values()}
    rest = np.array([lam[k] for k in range(lam.size) if k not in set(picked.values()) | conj])
    return CriticalPairs(eigenvalues={b: complex(lam[k]) for b, k in picked.items()},
                         right={b: res.right[:, k].copy() for b, k in picked.items()},
                         left={b: res.left[:, k].copy() for b, k in picked.items()},
                         others=rest, omega0=float(omega0))


def follows(reference: Mapping[str, complex], new: Mapping[str, complex], omega0: float,
            tol: float = FOLLOW_TOL) -> bool:
    """True when every branch moved by at most tol * omega_0 from its reference (safe to follow)."""
    return all(abs(complex(new[b]) - complex(reference[b])) <= tol * omega0 for b in BRANCHES)
