"""Critical eigenpairs of the pencil (L, E) and their gauge (Eq. 22, 79; Sec. V B).

A Hopf pair lam = beta + i omega (omega > 0) of E x' = L x has right and left
vectors L v = lam E v, w^H L = lam w^H E. Their scale and phase are free
(v -> s v, w -> w / conj(s)); every complex normal-form coefficient depends
on that choice (Sec. V B). The rule used here, in order:

1. |v|_2 = 1 (Euclidean norm of the right vector);
2. phase: either (a) the entry of v of largest modulus (first such index) is
   real positive, or (b) given a preceding pair (v^-, w^-), Eq. (79):
   s = (w^-)^H E v, v <- e^{-i arg s} v, w <- e^{-i arg s} w, which makes
   (w^-)^H E v = |s| positive real (branch continuity);
3. w scaled so that w^H E v = 1 (Eq. 22).

The conjugate pair (conj v, conj w) belongs to conj(lam). This is a private,
minimal normalization; ``analyses.eigen`` provides the general one.
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from analyses.errors import AnalysisInputError

__all__ = ["SEPARATION_TOL", "check_pencil", "hopf_pair"]

# Two eigenvalues closer than this (relative to max(1, |lam|)) are treated as
# repeated: the pair would not be simple and the normal form does not apply.
SEPARATION_TOL = 1e-9


def check_pencil(E, L) -> tuple[np.ndarray, np.ndarray]:
    """Validate and return (E, L) as real float (n, n) arrays."""
    arrays = []
    for name, A in (("E", E), ("L", L)):
        A = np.asarray(A)
        if A.ndim != 2 or A.shape[0] != A.shape[1]:
            raise AnalysisInputError(f"{name} must be a square matrix, got shape {A.shape}")
        if np.iscomplexobj(A) and np.any(A.imag != 0):
            raise AnalysisInputError(f"{name} must be real")
        A = np.real(A).astype(float)
        if not np.all(np.isfinite(A)):
            raise AnalysisInputError(f"{name} has non-finite entries")
        arrays.append(A)
    if arrays[0].shape != arrays[1].shape:
        raise AnalysisInputError(f"E and L shapes differ: {arrays[0].shape} vs {arrays[1].shape}")
    return arrays[0], arrays[1]


def hopf_pair(E, L, guess: complex, name: str = "lam", reference=None):
    """The simple Hopf eigenpair of (L, E) nearest ``guess``, in the gauge above.

    Parameters
    ----------
    E, L : (n, n) real pencil.
    guess : eigenvalue guess [1/s]; the root with positive imaginary part
        nearest to (Re guess, |Im guess|) is taken.
    name : key for error messages.
    reference : optional (v_prev, w_prev) pair for the Eq. (79) phase.

    Returns
    -------
    lam : complex eigenvalue, Im lam > 0.
    v, w : (n,) complex right/left vectors, |v| = 1, w^H E v = 1.
    """
    guess = complex(guess)
    target = complex(guess.real, abs(guess.imag))
    vals, vl, vr = sla.eig(L, E, left=True, right=True)
    finite = np.isfinite(vals)
    if not finite.any():
        raise AnalysisInputError("pencil (L, E) has no finite eigenvalues")
    idx = int(np.argmin(np.where(finite, np.abs(vals - target), np.inf)))
    lam = complex(vals[idx])
    tol = SEPARATION_TOL * max(1.0, abs(lam))
    if lam.imag <= tol:
        raise AnalysisInputError(f"{name}={guess}: nearest eigenvalue {lam:.6g} is not a Hopf pair "
                                 "(imaginary part not positive)")
    gaps = np.where(finite, np.abs(vals - lam), np.inf)
    gaps[idx] = np.inf
    if gaps.min() < tol:
        raise AnalysisInputError(f"{name}={guess}: eigenvalue {lam:.6g} is not simple")
    v, w = vr[:, idx], vl[:, idx]
    v = v / np.linalg.norm(v)
    if reference is None:
        j = int(np.argmax(np.abs(v)))
        v = v * (np.conj(v[j]) / abs(v[j]))
    overlap = np.vdot(w, E @ v)
    if abs(overlap) < 1e-12 * np.linalg.norm(w) * np.linalg.norm(E, 2):
        raise AnalysisInputError(f"{name}={guess}: left and right vectors are E-orthogonal "
                                 "(defective eigenvalue)")
    w = w / np.conj(overlap)
    if reference is not None:
        v_prev, w_prev = (np.asarray(a, dtype=complex) for a in reference)
        if v_prev.shape != v.shape or w_prev.shape != w.shape:
            raise AnalysisInputError(f"reference for {name} must be two ({len(v)},) vectors")
        s = np.vdot(w_prev, E @ v)
        if abs(s) == 0:
            raise AnalysisInputError(f"reference for {name} is E-orthogonal to the new pair")
        phase = np.exp(-1j * np.angle(s))
        v, w = v * phase, w * phase
    return lam, v, w
