"""Symmetric multilinear maps F2(x, y), F3(x, y, z) of Eq. (40) on complex vectors.

The nonlinear terms of E x' = L x + F2(x, x) + F3(x, x, x) (Eq. 40) enter the
homological equations (Eq. 82) as symmetric multilinear maps evaluated on
*complex* eigenvectors. This module turns the three ways a user may supply
them into one callable with that property:

* a callable ``F(x, y)`` / ``F(x, y, z)`` that is symmetric and multilinear
  on real vectors. It is extended to complex arguments by multilinearity
  (x = a + i b: F(x, y) = F(a, y_r) + i F(b, y_r) + ..., 2^k real calls), so
  a callable written for real arrays (one that calls ``np.abs`` or casts to
  float, say) still gives the right complex values;
* a dense tensor T of shape (n, n, n) or (n, n, n, n) with
  F(x, y)_i = T[i, j, k] x_j y_k; it is symmetrized over its argument
  indices, since only the symmetric part acts on x' = ... + F(x, x);
* a form q(x) = F(x, x) or c(x) = F(x, x, x) (one argument), recovered by
  polarization: F(x, y) = [q(x + y) - q(x - y)] / 4 and
  F(x, y, z) = sum_{s, t = +-1} s t c(x + s y + t z) / 24.

Shapes: vectors (n,); values (n,), complex.
"""
from __future__ import annotations

import inspect
import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from analyses.errors import AnalysisInputError

__all__ = ["SYMMETRY_TOL", "SymmetricMultilinear", "as_multilinear"]

# Relative symmetry defect above which a callable is rejected: a symmetric map
# evaluated in double precision shows ~1e-15; 1e-9 leaves room for callables
# that sum many terms but catches any genuinely non-symmetric map (defect O(1)).
SYMMETRY_TOL = 1e-9


@dataclass(frozen=True)
class SymmetricMultilinear:
    """A symmetric k-linear map R^n x ... x R^n -> R^n extended to C^n.

    Attributes
    ----------
    n : state dimension.
    order : number of arguments k (2 or 3).
    real_map : the map on real (n,) arguments; None for the zero map.
    """

    n: int
    order: int
    real_map: Callable | None

    def __call__(self, *args) -> np.ndarray:
        """F(x1, ..., xk) for complex (n,) arguments, value complex (n,)."""
        if len(args) != self.order:
            raise AnalysisInputError(f"F{self.order} takes {self.order} arguments, got {len(args)}")
        if self.real_map is None:
            return np.zeros(self.n, dtype=complex)
        parts = [(np.real(a).astype(float), np.imag(a).astype(float)) for a in args]
        out = np.zeros(self.n, dtype=complex)
        # Multilinearity: expand every argument into real + i imag; skip zero parts.
        for choice in itertools.product((0, 1), repeat=self.order):
            vecs = [parts[k][c] for k, c in enumerate(choice)]
            if any(not v.any() for v in vecs):
                continue
            out += (1j ** sum(choice)) * np.asarray(self.real_map(*vecs), dtype=float)
        return out


def as_multilinear(F, n: int, order: int, name: str) -> SymmetricMultilinear:
    """Normalize F2/F3 input (None, callable, form or dense tensor) for Eq. (40).

    Parameters
    ----------
    F : None (zero map); a callable with ``order`` arguments (symmetric
        multilinear on real (n,) vectors) or with one argument (the form
        F(x, x[, x]), polarized); or an array of shape (n,) * (order + 1).
    n : state dimension.
    order : 2 for F2, 3 for F3.
    name : key used in error messages ("F2", "F3").

    Raises
    ------
    AnalysisInputError
        Wrong tensor shape, complex tensor, wrong callable arity or output
        shape, non-finite values, or a non-symmetric callable.
    """
    if F is None:
        return SymmetricMultilinear(n, order, None)
    if callable(F):
        arity = _arity(F, order, name)
        real_map = F if arity == order else _polarize(F, order)
        _check_callable(real_map, n, order, name)
        return SymmetricMultilinear(n, order, real_map)
    T = np.asarray(F)
    if T.shape != (n,) * (order + 1):
        raise AnalysisInputError(f"{name} tensor must have shape {(n,) * (order + 1)}, "
                                 f"got {T.shape}")
    if np.iscomplexobj(T) and np.any(T.imag != 0):
        raise AnalysisInputError(f"{name} tensor must be real")
    T = np.real(T).astype(float)
    if not np.all(np.isfinite(T)):
        raise AnalysisInputError(f"{name} tensor has non-finite entries")
    perms = list(itertools.permutations(range(1, order + 1)))
    T = sum(np.transpose(T, (0,) + p) for p in perms) / len(perms)
    if order == 2:
        return SymmetricMultilinear(n, 2, lambda x, y: np.einsum("ijk,j,k->i", T, x, y))
    return SymmetricMultilinear(n, 3, lambda x, y, z: np.einsum("ijkl,j,k,l->i", T, x, y, z))


def _arity(F: Callable, order: int, name: str) -> int:
    try:
        params = inspect.signature(F).parameters.values()
    except (TypeError, ValueError):  # builtins without a signature: assume multilinear
        return order
    if any(p.kind == p.VAR_POSITIONAL for p in params):
        return order
    required = [p for p in params if p.default is p.empty
                and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(required) not in (1, order):
        raise AnalysisInputError(f"{name} must take 1 (form) or {order} (multilinear) arguments, "
                                 f"takes {len(required)}")
    return len(required)


def _polarize(form: Callable, order: int) -> Callable:
    if order == 2:
        return lambda x, y: (np.asarray(form(x + y)) - np.asarray(form(x - y))) / 4.0
    # c(x + s y + t z) = sum over ordered triples; the signed sum keeps only the
    # 6 orderings of (x, y, z) in each of the 4 sign pairs: 24 F(x, y, z).
    return lambda x, y, z: sum(s * t * np.asarray(form(x + s * y + t * z))
                               for s in (1.0, -1.0) for t in (1.0, -1.0)) / 24.0


def _check_callable(real_map: Callable, n: int, order: int, name: str) -> None:
    rng = np.random.default_rng(12345)
    args = [rng.standard_normal(n) for _ in range(order)]
    ref = np.asarray(real_map(*args))
    if ref.shape != (n,):
        raise AnalysisInputError(f"{name} must return shape ({n},), got {ref.shape}")
    if np.iscomplexobj(ref) and np.any(ref.imag != 0):
        raise AnalysisInputError(f"{name} must be real on real arguments")
    if not np.all(np.isfinite(ref)):
        raise AnalysisInputError(f"{name} returned non-finite values")
    scale = max(np.linalg.norm(ref), 1e-300)
    for perm in itertools.permutations(range(order)):
        other = np.asarray(real_map(*[args[p] for p in perm]), dtype=float)
        if np.linalg.norm(other - ref) > SYMMETRY_TOL * scale:
            raise AnalysisInputError(f"{name} is not symmetric in its arguments "
                                     f"(relative defect {np.linalg.norm(other - ref) / scale:.2e})")
