"""Controllability and observability gramians of the speed-free wake system.

The strictly proper wake subsystem of Eq. (19) and (75) is
``x' = A1 x + B1 u, y = C1 x`` (speed-free blocks; the physical system is
``(U A1, U B1, U C1)``). Its gramians solve

    A1 P + P A1^T + B1 B1^T = 0,        A1^T Q + Q A1 + C1^T C1 = 0.

Both are returned as low-rank Cholesky-type factors ``P ~ Z Z^T`` for
square-root balancing (:mod:`aero.reduction`).

Structure exploited (Appendix C, Eq. 72b-73): the wake generator is

    A1 = S1 + L R,

with ``S1`` the sparse first-order row transport of Eq. (73) (bidiagonal,
divided by the row spacing) and ``L R`` a low-rank term through the newly
shed row (rank = number of spanwise strips). A shifted solve
``(A1 + p I) x = b`` is a solve with ``S1 + p I`` plus the
Sherman-Morrison-Woodbury correction with a ``k x k`` capacitance matrix,
so one solve costs O(n k) per right-hand side. ``S1`` is lower triangular
with bandwidth = strips (``S1^T`` upper), so ``S1 + p I`` needs no
factorization (opt-in, ``SparsePlusLowRank(triangular=True)``): with uniform
rows, ``S1 = -I/dx + N/dx`` (N the shift by one row), its inverse is the
triangular Toeplitz series
``sum_k (-1/dx)^k N^k / (p - 1/dx)^(k+1)``, one (rows x rows) product on the
row blocks; otherwise LAPACK's banded triangular ``?tbtrs``; a sparse part
that is not triangular gets a sparse LU. Measured on the baseline wake: one
balanced truncation 48 ms instead of 74 ms with a sparse LU per shift.

Two paths, chosen by :func:`gramian_factor` (``method="auto"``):

* ``"dense"`` -- Bartels-Stewart (``scipy.linalg.solve_continuous_lyapunov``)
  and an eigen-factorization. Exact to round-off; O(n^3) time with a large
  constant (about 7 s at n = 1200 on one core), so it is used up to
  ``DENSE_MAX_STATES`` states and as the test reference.
* ``"adi"`` -- the residual-based low-rank ADI iteration (Li & White 2002;
  Benner, Kuerschner & Saak 2013, real handling of complex shift pairs) with
  projection shifts chosen greedily (Penzl's heuristic on Ritz values).
  Stops when the residual ``||A Z Z^T + Z Z^T A^T + B B^T||_2`` falls below
  ``tol * ||B^T B||_2``; the residual norm is exact and cheap because the
  residual is ``W W^T`` with ``W`` of size ``n x k``.

Shared input factor (:class:`InputFamilyFactor`, :func:`input_family_factor`):
with a fixed shift sequence the ADI iterates are linear in the input, so one
run on the shed-row injection ``L`` (``B1 = L R``) gives the controllability
factor of every input ``L G`` by one product (uncompressed); the structural
ports of all offsets at one fold angle share one run (measured on the
baseline map: neutral speeds within 3e-13 relative of separate ADI runs).

Column compression (:func:`compress_columns`): the right-hand side factor
is compressed first (B1 has m = control-point columns but rank <= strips;
C1^T has p = panel columns). The ADI factor ``Z`` is compressed at the end
the same way (its singular values are the square roots of the gramian
eigenvalues), so the discarded part of the gramian is below
``rank_tol**2`` relative in the 2-norm (times n for the pivoted-Cholesky
path used for wide factors). Defaults: ``tol = 1e-10`` (ADI residual),
``rank_tol = 1e-8`` (gramian eigenvalues below 1e-16 relative dropped), so
the gramian error is set by the ADI residual, not by the compression.

Measured (``benchmarks/reduction.py``, one core, shared machine): baseline
Z-fold wake (576 states, 144 panels) 0.2 s for both factors and the
balancing against 1.8 s for the dense path; reference wake (3072 states,
ranks 1562 / 327) about 4-6 s; Goland (2560 states) about 1.1-1.7 s. The
controllability factor is not very low rank: each strip is a delay line
whose gramian has ~26 eigenvalues above 1e-10 of 64 rows, times the strips.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Literal

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from aero.errors import AeroInputError

__all__ = [
    "DENSE_MAX_STATES",
    "RITZ_COLUMNS",
    "SparsePlusLowRank",
    "as_operator",
    "dense_of",
    "transpose_of",
    "shifted_solver",
    "compress_columns",
    "GramianFactor",
    "gramian_factor",
    "InputFamilyFactor",
    "input_family_factor",
]

DENSE_MAX_STATES = 300
"""Largest state dimension solved densely by ``method="auto"``."""

RITZ_COLUMNS = 200
"""Columns of recent ADI blocks on which projection shifts are computed."""

Method = Literal["auto", "dense", "adi"]


@dataclass(frozen=True)
class SparsePlusLowRank:
    """Wake generator in the structured form ``A = S + L R`` (Eq. 72b-73).

    Parameters
    ----------
    sparse : scipy.sparse matrix, shape (n, n)
        Row transport ``S1`` [1/m for the speed-free block].
    left : ndarray, shape (n, k)
        Left factor of the low-rank term (the newly-shed-row injection).
    right : ndarray, shape (k, n)
        Right factor (shed-row circulation as a function of the wake state).
    triangular : bool
        Solve a triangular sparse part without factorization (module docstring:
        Toeplitz series or LAPACK ``?tbtrs``) instead of a sparse LU. Equally exact
        (round-off); off by default because downstream Newton solves that stop at
        the round-off floor of their conditions (the double-Hopf point, ``ftol``
        1e-11) were tuned on the LU path and can miss their tolerance with a
        different round-off; the flutter map turns it on.
    """

    sparse: sp.csc_matrix
    left: np.ndarray
    right: np.ndarray
    triangular: bool = False

    def __post_init__(self) -> None:
        s = sp.csc_matrix(self.sparse)
        left = np.array(self.left, dtype=float, copy=True)
        right = np.array(self.right, dtype=float, copy=True)
        n = s.shape[0]
        if s.shape != (n, n) or n == 0:
            raise AeroInputError(f"sparse part must be square and non-empty, got shape {s.shape}")
        if left.ndim != 2 or left.shape[0] != n:
            raise AeroInputError(f"left factor must have shape ({n}, k), got {left.shape}")
        if right.shape != (left.shape[1], n):
            raise AeroInputError(f"right factor must have shape ({left.shape[1]}, {n}), got {right.shape}")
        if not (np.all(np.isfinite(s.data)) and np.all(np.isfinite(left)) and np.all(np.isfinite(right))):
            raise AeroInputError("structured generator contains non-finite entries")
        object.__setattr__(self, "sparse", s)
        object.__setattr__(self, "left", left)
        object.__setattr__(self, "right", right)

    @property
    def shape(self) -> tuple[int, int]:
        return self.sparse.shape

    @property
    def rank(self) -> int:
        """Rank k of the low-rank term."""
        return self.left.shape[1]

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        return self.sparse @ x + self.left @ (self.right @ x)

    def transpose(self) -> "SparsePlusLowRank":
        """``A^T = S^T + R^T L^T`` in the same structured form."""
        return SparsePlusLowRank(self.sparse.T.tocsc(), self.right.T, self.left.T, self.triangular)

    @property
    def T(self) -> "SparsePlusLowRank":
        return self.transpose()

    def toarray(self) -> np.ndarray:
        """Dense ``(n, n)`` matrix (for small systems and tests)."""
        return self.sparse.toarray() + self.left @ self.right

    def shifted_solver(self, p: complex) -> Callable[[np.ndarray], np.ndarray]:
        """Return ``x = solve(b)`` with ``(A + p I) x = b`` (Sherman-Morrison-Woodbury).

        ``(S + pI + L R)^-1 = M^-1 - M^-1 L (I + R M^-1 L)^-1 R M^-1`` with
        ``M = S + pI`` factored once by sparse LU; the capacitance matrix is
        ``k x k``.
        """
        n = self.shape[0]
        dtype = complex if np.iscomplexobj(p) and np.imag(p) != 0 else float
        p = p if dtype is complex else float(np.real(p))
        m_solve = self._banded_solver(p, dtype) if self.triangular else None
        if m_solve is None:
            m_solve = spla.splu((self.sparse + p * sp.identity(n, format="csc")).astype(dtype).tocsc()).solve
        if self.rank == 0:
            m_inv_l = cap_lu = None
        else:
            m_inv_l = m_solve(self.left.astype(dtype))
            cap_lu = sla.lu_factor(np.eye(self.rank) + self.right @ m_inv_l)

        def solve(b: np.ndarray) -> np.ndarray:
            b = np.asarray(b)
            if dtype is float and np.iscomplexobj(b):
                return solve(b.real) + 1j * solve(b.imag)
            y = m_solve(b.astype(dtype))
            if cap_lu is None:
                return y
            return y - m_inv_l @ sla.lu_solve(cap_lu, self.right @ y)

        return solve

    @cached_property
    def _band(self) -> tuple[str, int, np.ndarray] | None:
        """``(uplo, kd, ab)``: the sparse part in LAPACK triangular band storage, or None.

        The row transport S1 of Eq. (73) is lower triangular with bandwidth = strips
        (its transpose upper), so ``S + p I`` needs no factorization: one banded
        triangular solve (LAPACK ``?tbtrs``) per right-hand side block. None when S is
        not triangular or its band is wider than n/8 (then sparse LU).
        """
        coo = self.sparse.tocoo()
        n, off = self.shape[0], coo.row - coo.col
        if off.size == 0:
            return None
        if off.min() >= 0:
            uplo, kd, row = "L", int(off.max()), off
        elif off.max() <= 0:
            uplo, kd = "U", int(-off.min())
            row = kd + off
        else:
            return None
        if kd > n // 8:
            return None
        ab = np.zeros((kd + 1, n))
        np.add.at(ab, (row, coo.col), coo.data)
        return uplo, kd, ab

    @cached_property
    def _uniform_shift(self) -> tuple[str, int, float, float] | None:
        """``(uplo, kd, alpha, beta)`` when ``S = alpha I + beta N`` with N the shift by kd rows
        (down for 'L', up for 'U') and kd dividing n: the uniform row transport of Eq. (73)."""
        band = self._band
        if band is None:
            return None
        uplo, kd, ab = band
        n = self.shape[0]
        d_row, o_row = (0, kd) if uplo == "L" else (kd, 0)
        diag, off = ab[d_row], (ab[o_row, : n - kd] if uplo == "L" else ab[o_row, kd:])
        others = np.delete(ab, [d_row, o_row], axis=0)
        if kd == 0 or n % kd or np.any(others) or np.ptp(diag) != 0 or np.ptp(off) != 0 or off[0] == 0:
            return None
        return uplo, kd, float(diag[0]), float(off[0])

    def _banded_solver(self, p, dtype) -> Callable[[np.ndarray], np.ndarray] | None:
        """``b -> (S + p I)^-1 b`` by a banded triangular solve, or None (see :attr:`_band`).

        For a uniform row transport (:attr:`_uniform_shift`) the inverse is the
        triangular Toeplitz series ``sum_k (-beta)^k N^k / (alpha + p)^(k+1)`` (N is
        nilpotent), applied as one (rows x rows) product on the row blocks.
        """
        band = self._band
        if band is None:
            return None
        uni = self._uniform_shift
        if uni is not None:
            uplo, kd, alpha, beta = uni
            d = alpha + p
            if d == 0:
                return None
            rows = self.shape[0] // kd
            c = (-beta / d) ** np.arange(rows) / d
            k = np.arange(rows)
            lower = np.where(k[:, None] >= k[None, :], c[np.abs(k[:, None] - k[None, :])], 0.0).astype(dtype)
            T = lower if uplo == "L" else lower.T

            def toeplitz_solve(b: np.ndarray) -> np.ndarray:
                b = np.asarray(b, dtype=dtype)
                return (T @ b.reshape(rows, -1)).reshape(b.shape)

            return toeplitz_solve
        uplo, kd, ab0 = band
        ab = ab0.astype(dtype)
        ab[0 if uplo == "L" else kd] += p
        if np.any(ab[0 if uplo == "L" else kd] == 0):
            return None
        tbtrs = sla.lapack.ztbtrs if dtype is complex else sla.lapack.dtbtrs

        def m_solve(b: np.ndarray) -> np.ndarray:
            b = np.asarray(b, dtype=dtype)
            x, info = tbtrs(ab, b.reshape(b.shape[0], -1), uplo=uplo)
            if info != 0:
                raise AeroInputError(f"banded triangular solve failed (LAPACK info {info})")
            return x.reshape(b.shape)

        return m_solve


def as_operator(a) -> np.ndarray | SparsePlusLowRank:
    """Validate a wake generator: a dense ``(n, n)`` array or :class:`SparsePlusLowRank`."""
    if isinstance(a, SparsePlusLowRank):
        return a
    if sp.issparse(a):
        n = a.shape[0]
        return SparsePlusLowRank(a, np.zeros((n, 0)), np.zeros((0, n)))
    arr = np.array(a, dtype=float, copy=True)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
        raise AeroInputError(f"A1 must be a square non-empty matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise AeroInputError("A1 contains non-finite entries")
    return arr


def dense_of(a: np.ndarray | SparsePlusLowRank) -> np.ndarray:
    """Dense copy of an operator accepted by :func:`as_operator`."""
    return a.toarray() if isinstance(a, SparsePlusLowRank) else np.asarray(a)


def transpose_of(a: np.ndarray | SparsePlusLowRank) -> np.ndarray | SparsePlusLowRank:
    return a.transpose() if isinstance(a, SparsePlusLowRank) else np.asarray(a).T


def shifted_solver(a: np.ndarray | SparsePlusLowRank, p: complex) -> Callable[[np.ndarray], np.ndarray]:
    """``x = solve(b)`` with ``(A + p I) x = b`` for a dense or structured ``A``."""
    if isinstance(a, SparsePlusLowRank):
        return a.shifted_solver(p)
    lu = sla.lu_factor(a + p * np.eye(a.shape[0]))
    return lambda b: sla.lu_solve(lu, b)


def compress_columns(z: np.ndarray, rank_tol: float) -> np.ndarray:
    """Column compression ``Z -> Z'`` with ``Z' Z'^T ~ Z Z^T``.

    Narrow factors (``c <= n/4`` columns): thin SVD, keeping the left singular
    vectors with singular value above ``rank_tol * s_max`` (scaled by the
    singular values); the neglected part of ``Z Z^T`` is below
    ``rank_tol**2 * ||Z Z^T||_2``. Wide factors (ADI with a many-column
    right-hand side, ``c > n/4``): Gram matrix ``X = Z Z^T`` (one GEMM) and a
    pivoted Cholesky factorization (LAPACK ``pstrf``) stopped when the
    largest remaining pivot falls below ``rank_tol**2 * max(diag X)``; the
    neglected part is then below ``n * rank_tol**2 * ||X||_2`` (trace of the
    remaining Schur complement). Both are rank revealing; the pivoted
    Cholesky is several times faster than an SVD or eigen-decomposition of
    an ``n x n`` matrix (level-3 BLAS throughout) and keeps slightly more columns.

    Parameters
    ----------
    z : ndarray, shape (n, c)
    rank_tol : float
        Relative singular-value cut-off, in (0, 1).

    Returns
    -------
    ndarray, shape (n, c') with c' <= min(n, c).
    """
    n, c = z.shape
    if c == 0:
        return z
    if 4 * c > n:
        x = z @ z.T
        scale = float(np.max(np.diag(x)))
        if scale <= 0.0:
            return z[:, :0]
        fac, piv, rank, info = sla.lapack.dpstrf(x, tol=rank_tol**2 * scale, lower=1)
        if info < 0:
            raise AeroInputError(f"pivoted Cholesky failed (LAPACK info {info})")
        out = np.zeros((n, rank))
        out[piv - 1] = np.tril(fac[:, :rank])
        return out
    u, s, _ = sla.svd(z, full_matrices=False, lapack_driver="gesdd")
    if s[0] == 0.0:
        return z[:, :0]
    keep = int(np.count_nonzero(s > rank_tol * s[0]))
    return u[:, :keep] * s[:keep]


@dataclass(frozen=True)
class GramianFactor:
    """Low-rank factor of a gramian, ``X ~ Z Z^T``.

    Attributes
    ----------
    factor : ndarray, shape (n, r)
        ``Z``; for the speed-free blocks the gramian has units of the
        input/output squared times metres (``X`` of ``(U A1, U B1)`` is ``U X``).
    method : str
        ``"dense"`` or ``"adi"``.
    residual : float
        ``||A X + X A^T + B B^T||_2 / ||B^T B||_2`` of the returned factor
        before the final column compression (ADI) or of the dense solve.
    iterations : int
        ADI steps (0 for the dense path).
    shifts : ndarray, complex
        ADI shifts used, in order.
    """

    factor: np.ndarray
    method: str
    residual: float
    iterations: int
    shifts: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))

    @property
    def rank(self) -> int:
        return self.factor.shape[1]

    def toarray(self) -> np.ndarray:
        return self.factor @ self.factor.T


def _dense_factor(a: np.ndarray, b: np.ndarray, rank_tol: float) -> GramianFactor:
    rhs = b @ b.T
    x = sla.solve_continuous_lyapunov(a, -rhs)
    x = 0.5 * (x + x.T)
    resid = np.linalg.norm(a @ x + x @ a.T + rhs, 2) / max(np.linalg.norm(rhs, 2), np.finfo(float).tiny)
    w, u = sla.eigh(x)
    if w[0] < -1e-8 * max(w[-1], np.finfo(float).tiny):
        # a stable A with B != 0 gives X >= 0; an indefinite X means A is not stable
        raise AeroInputError(f"gramian is indefinite (min eigenvalue {w[0]:.3e}): A1 is not stable")
    w = np.clip(w[::-1], 0.0, None)
    u = u[:, ::-1]
    keep = int(np.count_nonzero(np.sqrt(w) > rank_tol * np.sqrt(w[0]))) if w[0] > 0 else 0
    return GramianFactor(u[:, :keep] * np.sqrt(w[:keep]), "dense", float(resid), 0)


def _penzl_select(candidates: np.ndarray, used: np.ndarray, count: int) -> list[complex]:
    """Greedy shift choice: repeatedly take the candidate where the ADI rational
    ``prod |(t - conj p)/(t + p)|`` over all shifts so far is largest.

    Candidates are stable Ritz values (Re < 0); complex ones come with their
    conjugate, which is then used as the pair's second shift.
    """
    cands = candidates[np.imag(candidates) >= 0]
    chosen: list[complex] = []
    pool = list(used)
    for _ in range(count):
        if cands.size == 0:
            break
        mag = np.ones(cands.size)
        for p in pool:
            mag *= np.abs((cands - np.conj(p)) / (cands + p))
        i = int(np.argmax(mag))
        p = complex(cands[i])
        cands = np.delete(cands, i)
        chosen.append(p)
        pool.append(p)
        if p.imag != 0:
            pool.append(np.conj(p))
    return chosen


def _ritz_shifts(a, basis: np.ndarray) -> np.ndarray:
    q, _ = sla.qr(basis, mode="economic")
    h = q.T @ (a @ q)
    ritz = sla.eigvals(h)
    # mirror unstable Ritz values into the left half plane (they still carry
    # the frequency information); drop exact zeros
    ritz = np.where(np.real(ritz) < 0, ritz, -np.conj(ritz))
    ritz = ritz[np.abs(ritz) > 0]
    ritz = np.where(np.abs(np.imag(ritz)) < 1e-10 * np.abs(ritz), np.real(ritz) + 0j, ritz)
    return ritz


def _adi_run(a, b: np.ndarray, tol: float, rank_tol: float, max_iter: int, shifts_per_cycle: int,
             keep_blocks: bool = False):
    """Low-rank ADI iterations on ``A X + X A^T + B B^T = 0`` (module docstring).

    Returns ``(blocks, w, resid, iterations, shifts)``. With ``keep_blocks`` every block
    has exactly ``b.shape[1]`` columns (a complex shift pair gives two) and nothing is
    compressed, so the blocks are linear in ``b`` (:class:`InputFamilyFactor`).
    """
    w = b.copy()
    b_norm = np.linalg.norm(b.T @ b, 2)
    blocks: list[np.ndarray] = []
    used: list[complex] = []
    queue: list[complex] = []
    resid = np.linalg.norm(w.T @ w, 2) / b_norm
    n = b.shape[0]
    latest: list[np.ndarray] = []   # raw recent blocks, for the projection shifts
    stored = 0
    it = 0
    while resid > tol and it < max_iter:
        if not queue:
            # Ritz values on the latest blocks (as many as fit in RITZ_COLUMNS,
            # at least one): one block alone under-samples the transport
            # spectrum and repeats near-identical low-frequency shifts
            # (106 vs 53 steps for the 3072-state reference wake)
            recent, cols = [], 0
            for blk in reversed(latest or [b]):
                if recent and cols + blk.shape[1] > RITZ_COLUMNS:
                    break
                recent.append(blk)
                cols += blk.shape[1]
            queue = _penzl_select(_ritz_shifts(a, np.hstack(recent)), np.array(used), shifts_per_cycle)
            if not queue:
                raise AeroInputError("ADI found no stable shifts: is A1 stable?")
        p = queue.pop(0)
        v = shifted_solver(a, p)(w)
        if p.imag == 0.0:
            p = p.real
            w = w - 2.0 * p * v
            new = np.sqrt(-2.0 * p) * v
            used.append(p)
            it += 1
            parts = [new]
        else:
            gamma = 2.0 * np.sqrt(-p.real)
            delta = p.real / p.imag
            re_part = v.real + delta * v.imag
            w = w + gamma**2 * re_part
            parts = [gamma * re_part, gamma * np.sqrt(delta**2 + 1.0) * v.imag]
            new = np.hstack(parts)
            used += [p, np.conj(p)]
            it += 2
        if keep_blocks:
            blocks += parts
        else:
            blocks.append(new)
        latest = (latest + [new])[-8:]
        stored += new.shape[1]
        if stored > 2 * n and not keep_blocks:
            # bound the memory: compress what has been accumulated (<= n columns)
            blocks = [compress_columns(np.hstack(blocks), rank_tol)]
            stored = blocks[0].shape[1]
        resid = np.linalg.norm(w.T @ w, 2) / b_norm
    if resid > tol:
        raise AeroInputError(f"low-rank ADI did not reach tol={tol:g} in {max_iter} steps (residual {resid:.2e})")
    return blocks, w, resid, it, np.array(used, dtype=complex)


def _adi_factor(a, b: np.ndarray, tol: float, rank_tol: float, max_iter: int,
                shifts_per_cycle: int) -> GramianFactor:
    blocks, _, resid, it, used = _adi_run(a, b, tol, rank_tol, max_iter, shifts_per_cycle)
    z = compress_columns(np.hstack(blocks), rank_tol)
    return GramianFactor(z, "adi", float(resid), it, used)


@dataclass(frozen=True, eq=False)
class InputFamilyFactor:
    """Gramian factors for every input ``B = L G`` through one fixed left factor ``L`` (n x s).

    With a fixed shift sequence the low-rank ADI iterates are linear in the input,
    so one run on ``L`` gives the factor of any ``B = L G`` (G: s x m) as one
    product, ``Z(L G) = [Z_1 G, Z_2 G, ...]`` over the blocks ``Z_k`` (n x s) of
    ``L``, with residual factor ``W(L) G``. The wake is driven through its shed row
    only (``B1 = L_in R_in``, Eq. 72b), so one run per lattice serves every
    structural port set of that lattice (every eps_A at one fold angle). The
    residual of each ``B`` is computed exactly (:meth:`factor`); it is at most
    ``cond(L^T L)`` times the residual of the run on ``L`` (1 for the shed-row
    injection, ``L^T L = I / dx^2``).

    Attributes
    ----------
    left : (n, s)      L
    blocks : (n, k, s) ADI blocks of L, uncompressed
    residual_factor : (n, s)  W(L), ADI residual ``W W^T``
    iterations : int; shifts : complex ndarray
    """

    left: np.ndarray
    blocks: np.ndarray
    residual_factor: np.ndarray
    iterations: int
    shifts: np.ndarray

    def factor(self, g: np.ndarray, tol: float = 1e-10) -> GramianFactor:
        """Factor of the gramian of ``(A, L G)``, uncompressed (``n x k m``); raises if its
        relative ADI residual exceeds `tol`."""
        g = np.asarray(g, dtype=float)
        if g.ndim != 2 or g.shape[0] != self.left.shape[1]:
            raise AeroInputError(f"G must have shape ({self.left.shape[1]}, m), got {g.shape}")
        b = self.left @ g
        w = self.residual_factor @ g
        resid = np.linalg.norm(w.T @ w, 2) / max(np.linalg.norm(b.T @ b, 2), np.finfo(float).tiny)
        if resid > tol:
            raise AeroInputError(f"shared ADI factor: residual {resid:.2e} of this input exceeds tol={tol:g}")
        n, k, s = self.blocks.shape
        z = (self.blocks.reshape(n * k, s) @ g).reshape(n, -1)   # [Z_1 G, Z_2 G, ...] in one GEMM
        return GramianFactor(z, "adi-family", float(resid), self.iterations, self.shifts)


def input_family_factor(a, left: np.ndarray, *, tol: float = 1e-10, rank_tol: float = 1e-8,
                        max_iter: int = 400, shifts_per_cycle: int = 10) -> InputFamilyFactor:
    """One low-rank ADI run on the input factor `left` (n x s), kept uncompressed
    (:class:`InputFamilyFactor`); options as :func:`gramian_factor`."""
    a = as_operator(a)
    left = np.array(left, dtype=float, copy=True)
    n = a.shape[0]
    if left.ndim != 2 or left.shape[0] != n or left.shape[1] == 0 or not np.all(np.isfinite(left)):
        raise AeroInputError(f"left factor must be a finite ({n}, s) array with s >= 1, got {left.shape}")
    blocks, w, _, it, used = _adi_run(a, left, tol, rank_tol, max_iter, shifts_per_cycle, keep_blocks=True)
    return InputFamilyFactor(left, np.stack(blocks, axis=1), w, it, used)


def gramian_factor(
    a,
    b: np.ndarray,
    *,
    method: Method = "auto",
    tol: float = 1e-10,
    rank_tol: float = 1e-8,
    max_iter: int = 400,
    shifts_per_cycle: int = 10,
) -> GramianFactor:
    """Low-rank factor ``Z`` of the solution of ``A X + X A^T + B B^T = 0``.

    For the observability gramian call ``gramian_factor(A1^T, C1^T)``
    (use :func:`transpose_of` for structured operators).

    Parameters
    ----------
    a : ndarray (n, n) or SparsePlusLowRank
        Stable generator (speed-free ``A1`` [1/m] or its transpose).
    b : ndarray, shape (n, m)
        Input factor (``B1`` or ``C1^T``).
    method : {"auto", "dense", "adi"}
        ``"auto"`` uses the dense path for ``n <= DENSE_MAX_STATES``.
    tol : float
        ADI stopping tolerance on the relative residual 2-norm.
    rank_tol : float
        Relative singular-value cut-off for compressing ``b`` and ``Z``
        (gramian eigenvalues below ``rank_tol**2`` relative are dropped).
    max_iter : int
        Maximum number of ADI shifts.
    shifts_per_cycle : int
        Shifts chosen from each Ritz-value set before new Ritz values are computed.

    Returns
    -------
    GramianFactor
    """
    a = as_operator(a)
    n = a.shape[0]
    b = np.array(b, dtype=float, copy=True)
    if b.ndim != 2 or b.shape[0] != n:
        raise AeroInputError(f"input factor must have shape ({n}, m), got {b.shape}")
    if not np.all(np.isfinite(b)):
        raise AeroInputError("input factor contains non-finite entries")
    if not (0 < tol < 1 and 0 < rank_tol < 1):
        raise AeroInputError(f"tol and rank_tol must lie in (0, 1), got {tol}, {rank_tol}")
    if method not in ("auto", "dense", "adi"):
        raise AeroInputError(f"method must be 'auto', 'dense' or 'adi', got {method!r}")
    if method == "auto":
        method = "dense" if n <= DENSE_MAX_STATES else "adi"
    if method == "dense":
        return _dense_factor(dense_of(a), b, rank_tol)
    b = compress_columns(b, rank_tol)
    if b.shape[1] == 0:
        return GramianFactor(np.zeros((n, 0)), "adi", 0.0, 0)
    return _adi_factor(a, b, tol, rank_tol, max_iter, shifts_per_cycle)
