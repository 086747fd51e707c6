"""Vector-valued polynomials in the center coordinates zeta (Eq. 81).

A homogeneous polynomial map P(zeta) = sum_m P_m zeta^m is stored as a dict
{m: P_m} with m a tuple of exponents (m_1, ..., m_k), zeta^m =
prod_i zeta_i^{m_i}, and P_m a complex (n,) array. The coefficients are
monomial coefficients, not entries of a symmetric tensor: K_2(zeta, zeta) of
Eq. (81) corresponds to {m: K_m} with |m| = 2 and no multinomial factors.
"""
from __future__ import annotations

import itertools
from collections.abc import Callable
from math import factorial

import numpy as np

__all__ = [
    "monomials",
    "unit",
    "add_monomials",
    "multilinear_of_polys",
    "derivative_along",
    "monomial_values",
    "monomial_gradients",
]

Monomial = tuple[int, ...]
Poly = dict[Monomial, np.ndarray]


def monomials(k: int, degree: int) -> list[Monomial]:
    """All exponent tuples of total ``degree`` in k variables, lexicographically descending."""
    out = []
    for combo in itertools.combinations_with_replacement(range(k), degree):
        m = [0] * k
        for i in combo:
            m[i] += 1
        out.append(tuple(m))
    return sorted(out, reverse=True)


def unit(k: int, i: int) -> Monomial:
    """Exponent tuple of the linear monomial zeta_i."""
    return tuple(int(j == i) for j in range(k))


def add_monomials(*ms: Monomial) -> Monomial:
    return tuple(int(sum(col)) for col in zip(*ms))


def multilinear_of_polys(F: Callable, polys: list[Poly], degree: int) -> Poly:
    """Degree-``degree`` part of F(P_1(zeta), ..., P_k(zeta)).

    F is a k-linear map on complex (n,) vectors. When all P_i are the same
    dict and F is symmetric, each unordered choice of monomials is evaluated
    once and weighted by its number of orderings.
    """
    out: Poly = {}
    if all(p is polys[0] for p in polys):
        keys = list(polys[0])
        for combo in itertools.combinations_with_replacement(range(len(keys)), len(polys)):
            ms = [keys[c] for c in combo]
            if sum(sum(m) for m in ms) != degree:
                continue
            weight = factorial(len(combo))
            for c in set(combo):
                weight //= factorial(combo.count(c))
            _accumulate(out, add_monomials(*ms), weight * F(*[polys[0][m] for m in ms]))
        return out
    for ms in itertools.product(*[list(p) for p in polys]):
        if sum(sum(m) for m in ms) != degree:
            continue
        _accumulate(out, add_monomials(*ms), F(*[p[m] for p, m in zip(polys, ms)]))
    return out


def derivative_along(P: Poly, Q: Poly, degree: int) -> Poly:
    """Degree-``degree`` part of DP(zeta) Q(zeta) for a reduced field Q.

    Q maps zeta to C^k ({m: (k,) array}); D(zeta^m) Q = sum_i m_i zeta^(m - e_i) Q_i.
    """
    out: Poly = {}
    for m, p in P.items():
        for i, mi in enumerate(m):
            if mi == 0:
                continue
            lowered = tuple(e - (j == i) for j, e in enumerate(m))
            for q_m, q in Q.items():
                if sum(lowered) + sum(q_m) == degree and q[i] != 0:
                    _accumulate(out, add_monomials(lowered, q_m), mi * q[i] * p)
    return out


def _accumulate(out: Poly, m: Monomial, value) -> None:
    value = np.asarray(value, dtype=complex)
    out[m] = out[m] + value if m in out else value.copy()


def monomial_values(exponents: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """zeta^m for every row m of ``exponents`` (M, k); zeta (..., k) -> (..., M)."""
    return np.prod(zeta[..., None, :] ** exponents, axis=-1)


def monomial_gradients(exponents: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """d zeta^m / d zeta_i for zeta (k,): array (M, k)."""
    k = exponents.shape[1]
    grads = np.zeros((exponents.shape[0], k), dtype=complex)
    for i in range(k):
        lowered = np.clip(exponents - np.eye(k, dtype=int)[i], 0, None)
        grads[:, i] = exponents[:, i] * np.prod(zeta ** lowered, axis=-1)
    return grads
