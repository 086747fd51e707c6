"""Sparse-plus-low-rank generator of the wake block and its shifted solves (Eq. 19, 21).

The wake block of the descriptor pencil (Eq. 21) is U A with input U B, and
for a transported wake both are structured (Appendix C, Eq. 72b-73):

    A = S + L R,        B = L_B R_B,

S sparse (n, n) (the row transport), L (n, k), R (k, n) (feedback through the
newly shed row), L_B (n, k_B), R_B (k_B, m) (only the first row is driven),
k, k_B << n. This module knows nothing of wakes: it is the generic
description and the shifted resolvent the structural Schur complement needs,

    (lam I - U A)^-1 = U^-1 (mu I - A)^-1,      mu = lam / U,

by the Sherman-Morrison-Woodbury identity around G(mu) = (mu I - S)^-1:

    (mu I - A)^-1 = G + G L C^-1 R G,           C = I_k - R G L   (k x k).

Two ways to apply G, same results to round-off (tested against dense solves):

* **Sparse LU** (:class:`ShiftedResolvent`, any S): one ``splu`` of
  lam I - U S per shift, O(n (k + k_B)) per shift after it. A triangular S is
  factored in natural order without pivoting (no fill, exact substitution).
* **Shifted nilpotent** (S = a I + N with N strictly triangular, e.g. a
  row transport of equal rows): G = sum_{j<p} N^j t^{j+1}, t = 1/(mu - a),
  N^p = 0. Projections X G Y are then polynomials in t whose matrix
  coefficients (moments X N^j Y) are computed once, so evaluating
  X (mu I - A)^-1 L_B and its mu-derivative costs O(p r c) with no
  n-dimensional work at all (:class:`ProjectedResolvent`); a vector solve
  uses the doubling product G = t prod_i (I + (t N)^(2^i)) with the
  precomputed sparse powers N^(2^i), log2(p) sparse products for a whole
  batch of shifts. Where the moment sum would amplify round-off
  (sum_j |t|^(j+1) ||X N^j Y|| > 1e4 ||X G Y||, far left of the structural
  range) the sparse-LU path is used instead; likewise for a vector solve
  whose doubling product would grow like (|t| ||N||)^(2^m - 1) > 1e4.

The powers N^j grow like ||N||^j (a wake of p rows at spacing dx has
||N|| = 1/dx, so 173 rows of c/24 reach 1e367 and overflow): the moments and
the doubling powers are therefore stored for N / s with s the power of two
nearest ||N||_inf, and evaluated with t s in place of t. The scaling is exact
in floating point (s is a power of two), so the values are those of the
unscaled sums wherever those are representable.

Woodbury loses digits where lam I - U A is far from normal (|t| ||N|| >~ 3,
well left of any structural eigenvalue): the vectors of
:class:`ProjectedResolvent` are therefore checked by their backward error
(structured matvec, O(n k)) and refined with the sparse LU until it is below
1e-14.

Products with A, A^H, B and the Frobenius norms needed by the Eq. (22)
residuals are also given here, so no n x n array is ever formed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from analyses.errors import AnalysisInputError

__all__ = ["StructuredGenerator", "ShiftedResolvent", "ProjectedResolvent"]

MOMENT_AMPLIFICATION_MAX = 1e4
"""Largest round-off amplification of the shifted-nilpotent path: of the moment sum,
sum_j |t^(j+1)| ||M_j|| / ||sum_j t^(j+1) M_j||, and of the doubling product,
(|t| ||N||_inf)^(2^m - 1) for m doubling powers. Beyond it the sparse-LU path is used
(about 1 in the structural range of a wake, see the module docstring)."""

BACKWARD_ERROR_MAX = 1e-14
"""Vector solves are refined until ||rhs - (lam I - U A) x|| <= this * ((|lam| + U ||A||_F) ||x|| + ||rhs||)."""

_POWER_FILL_MAX = 16
"""The doubling powers N^(2^i) may hold at most this many times nnz(S) + n entries in total."""


def _power_of_two(x: float) -> float:
    """The power of two nearest x > 0 (1 for x = 0): an exact scale factor."""
    return float(2.0 ** round(np.log2(x))) if x > 0 else 1.0


@dataclass(frozen=True, eq=False)
class _Nilpotent:
    """S = a I + N, N strictly triangular, stored scaled by the power of two s ~ ||N||_inf.

    a : diagonal of S; Ns : N / s (csr); powers, powers_h : (N / s)^(2^i) and their
    adjoints, i = 0 .. m-1 with (N / s)^(2^m) = 0; n_inf : ||N||_inf [1/m]; scale : s.
    """

    a: complex
    Ns: sp.csr_matrix
    powers: tuple
    powers_h: tuple
    n_inf: float
    scale: float


def _dense(name, a, shape):
    a = np.asarray(a)
    if a.dtype.kind not in "fc":
        a = a.astype(float)
    if a.shape != shape:
        raise AnalysisInputError(f"structured generator: {name} has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise AnalysisInputError(f"structured generator: {name} contains non-finite entries")
    return np.array(a, copy=True)


@dataclass(frozen=True, eq=False)
class StructuredGenerator:
    """A = S + L R (n, n) and B = L_B R_B (n, m), per unit speed (module docstring).

    Parameters
    ----------
    sparse : scipy.sparse or ndarray (n, n)
        S, e.g. the row transport [1/m].
    left, right : (n, k), (k, n)
        Low-rank factors of A - S (k may be 0).
    input_left, input_right : (n, k_B), (k_B, m)
        Factors of B.
    """

    sparse: sp.csc_matrix
    left: np.ndarray
    right: np.ndarray
    input_left: np.ndarray
    input_right: np.ndarray

    def __post_init__(self):
        s = sp.csc_matrix(self.sparse)
        n = s.shape[0]
        if s.shape != (n, n) or n == 0:
            raise AnalysisInputError(f"structured generator: sparse part must be square, got shape {s.shape}")
        if not np.all(np.isfinite(s.data)):
            raise AnalysisInputError("structured generator: sparse part contains non-finite entries")
        left = np.asarray(self.left)
        if left.ndim != 2 or left.shape[0] != n:
            raise AnalysisInputError(f"structured generator: left has shape {left.shape}, expected ({n}, k)")
        il, ir = np.asarray(self.input_left), np.asarray(self.input_right)
        if il.ndim != 2 or il.shape[0] != n:
            raise AnalysisInputError(f"structured generator: input_left has shape {il.shape}, expected ({n}, k_B)")
        if ir.ndim != 2 or ir.shape[0] != il.shape[1]:
            raise AnalysisInputError(f"structured generator: input_right has shape {ir.shape}, "
                                     f"expected ({il.shape[1]}, m)")
        s.eliminate_zeros()
        object.__setattr__(self, "sparse", s)
        object.__setattr__(self, "left", _dense("left", left, left.shape))
        object.__setattr__(self, "right", _dense("right", self.right, (left.shape[1], n)))
        object.__setattr__(self, "input_left", _dense("input_left", il, il.shape))
        object.__setattr__(self, "input_right", _dense("input_right", ir, ir.shape))
        tri = sp.tril(s).nnz == s.nnz or sp.triu(s).nnz == s.nnz
        object.__setattr__(self, "_triangular", bool(tri))
        # L_B = L (a transported wake): then (mu I - A)^-1 L_B = G L C^-1 needs no extra columns
        same = il.shape == left.shape and np.array_equal(self.input_left, self.left)
        object.__setattr__(self, "_input_is_left", bool(same))
        object.__setattr__(self, "_nilpotent", self._nilpotent_part() if tri else None)
        object.__setattr__(self, "_adjoint", (s.conj().T.tocsr(), self.right.conj().T.copy(),
                                              self.left.conj().T.copy()))

    # ---------------------------------------------------------------- structure
    def _nilpotent_part(self):
        # S = a I + N with N strictly triangular: keep a, the scaled N / s (csr), its doubling
        # powers (N / s)^(2^i), ||N||_inf and the power-of-two scale s (module docstring)
        d = self.sparse.diagonal()
        if not np.all(d == d[0]):
            return None
        a = float(d[0]) if np.isrealobj(d) else complex(d[0])
        N = (self.sparse - a * sp.identity(self.n, format="csc")).tocsr()
        N.eliminate_zeros()
        n_inf = float(abs(N).sum(axis=1).max()) if N.nnz else 0.0
        scale = _power_of_two(n_inf)
        Ns = (N * (1.0 / scale)).tocsr()                   # exact: 1 / scale is a power of two
        powers, P, budget = [], Ns, _POWER_FILL_MAX * (self.sparse.nnz + self.n)
        while P.nnz:
            powers.append(P)
            budget -= P.nnz
            if budget < 0:
                return None
            P = (P @ P).tocsr()
            P.eliminate_zeros()
        return _Nilpotent(a, Ns, tuple(powers), tuple(p.conj().T.tocsr() for p in powers), n_inf, scale)

    @property
    def n(self) -> int:
        """State dimension n."""
        return self.sparse.shape[0]

    @property
    def rank(self) -> int:
        """Rank k of the low-rank part of A."""
        return self.left.shape[1]

    @property
    def n_inputs(self) -> int:
        """Number of input columns m of B."""
        return self.input_right.shape[1]

    @property
    def shifted_nilpotent(self) -> bool:
        """True when S = a I + N with N strictly triangular (the moment path applies)."""
        return self._nilpotent is not None

    # ---------------------------------------------------------------- products
    def A(self) -> np.ndarray:
        """Dense A = S + L R, (n, n) (tests and small systems only)."""
        return self.sparse.toarray() + self.left @ self.right

    def B(self) -> np.ndarray:
        """Dense B = L_B R_B, (n, m)."""
        return self.input_left @ self.input_right

    def matvec(self, X: np.ndarray) -> np.ndarray:
        """A X for X (n,) or (n, c)."""
        return self.sparse @ X + self.left @ (self.right @ X)

    def rmatvec(self, X: np.ndarray) -> np.ndarray:
        """A^H X for X (n,) or (n, c)."""
        Sh, Rh, Lh = self._adjoint
        return Sh @ X + Rh @ (Lh @ X)

    def norm_A(self) -> float:
        """Frobenius norm ||S + L R||_F without forming A: O(nnz(S) k + n k^2)."""
        s = self.sparse.tocoo()
        L, R = self.left, self.right
        cross = np.sum(np.conj(s.data) * np.einsum("ik,ki->i", L[s.row], R[:, s.col])) if s.nnz else 0.0
        lr2 = np.real(np.trace((L.conj().T @ L) @ (R @ R.conj().T))) if self.rank else 0.0
        return float(np.sqrt(max(np.sum(np.abs(s.data) ** 2) + 2.0 * np.real(cross) + lr2, 0.0)))

    def check(self, A: np.ndarray, B: np.ndarray, *, tol: float = 1e-10, seed: int = 0) -> None:
        """Raise AnalysisInputError unless dense A, B equal the structured form.

        Probed with three random vectors (O(n^2) work, no n x n product): the
        relative mismatch ||A x - (S + L R) x|| / (||A||_F ||x||) must stay below
        tol, likewise for B.
        """
        A, B = np.asarray(A), np.asarray(B)
        if A.shape != (self.n, self.n) or B.shape != (self.n, self.n_inputs):
            raise AnalysisInputError(f"structured generator is for A {(self.n, self.n)}, B {(self.n, self.n_inputs)}; "
                                     f"got A {A.shape}, B {B.shape}")
        rng = np.random.default_rng(seed)
        x, u = rng.standard_normal((self.n, 3)), rng.standard_normal((self.n_inputs, 3))
        ea = np.linalg.norm(A @ x - self.matvec(x)) / (max(np.linalg.norm(A), 1e-300) * np.linalg.norm(x))
        eb = np.linalg.norm(B @ u - self.input_left @ (self.input_right @ u)) / (
            max(np.linalg.norm(B), 1e-300) * np.linalg.norm(u))
        if not (ea <= tol and eb <= tol):
            raise AnalysisInputError(f"structured generator does not match the primitives: relative mismatch "
                                     f"A {ea:.1e}, B {eb:.1e} > {tol:g}")

    # ---------------------------------------------------------------- solves
    def resolvent(self, lam: complex, U: float) -> "ShiftedResolvent":
        """(lam I - U A)^-1 at lam [1/s] and speed U [m/s] by sparse LU + Woodbury."""
        return ShiftedResolvent(self, lam, U)

    def projected(self, X: np.ndarray) -> "ProjectedResolvent":
        """lam -> X (lam I - U A)^-1 L_B and its lam-derivative for fixed output rows X (r, n)."""
        return ProjectedResolvent(self, X)

    def g_solve(self, mu, Y: np.ndarray, *, herm: bool = False) -> np.ndarray:
        """G(mu) Y = (mu I - S)^-1 Y column by column (mu (c,) or scalar, Y (n, c)); herm: G(mu)^H Y.

        Doubling product on the shifted-nilpotent structure, else sparse LU per distinct mu.
        """
        Y = np.asarray(Y)
        vec = Y.ndim == 1
        Y = Y[:, None] if vec else Y
        mu = np.broadcast_to(np.asarray(mu, dtype=complex), (Y.shape[1],))
        X = np.empty(Y.shape, complex)
        lu_cols = np.arange(Y.shape[1])
        if self._nilpotent is not None:
            nil = self._nilpotent
            powers = nil.powers_h if herm else nil.powers
            t = 1.0 / (mu - nil.a)
            # columns whose doubling product could amplify round-off go to the sparse LU
            ok = np.ones(mu.size, bool)
            if powers:
                ok = (2 ** len(powers) - 1) * np.log(np.abs(t) * nil.n_inf) <= np.log(MOMENT_AMPLIFICATION_MAX)
            lu_cols = np.flatnonzero(~ok)
            if herm:
                t = np.conj(t)
            t = t[ok]
            Xo = Y[:, ok].astype(complex)
            tp = t * nil.scale                      # N^(2^i) t^(2^i) = (N / s)^(2^i) (t s)^(2^i)
            for P in powers:
                Xo = Xo + (P @ Xo) * tp
                tp = tp * tp
            X[:, ok] = Xo * t
        for m in np.unique(mu[lu_cols]):
            cols = lu_cols[mu[lu_cols] == m]
            lu = _sparse_lu(self, m, 1.0, force_complex=True)
            X[:, cols] = lu.solve(np.ascontiguousarray(Y[:, cols], dtype=complex), trans="H" if herm else "N")
        return X[:, 0] if vec else X


def _sparse_lu(gen: StructuredGenerator, lam, U, force_complex=False):
    lam = complex(lam)
    dtype = complex if (lam.imag != 0.0 or force_complex) else float
    shift = lam if dtype is complex else lam.real
    J = (sp.identity(gen.n, dtype=dtype, format="csc") * shift - U * gen.sparse).tocsc()
    opts = dict(permc_spec="NATURAL", diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True)) if gen._triangular else {}
    try:
        return spla.splu(J, **opts)
    except RuntimeError:
        raise AnalysisInputError(f"lam I - U S is singular at lam={lam}, U={U}") from None


class ShiftedResolvent:
    """R(lam) = (lam I - U A)^-1 for one (lam, U) by sparse LU of lam I - U S + Woodbury.

    Raises AnalysisInputError when lam I - U S or the capacitance matrix is
    singular (lam an eigenvalue of U S or of U A).
    """

    def __init__(self, gen: StructuredGenerator, lam: complex, U: float):
        self.gen, self.lam, self.U = gen, complex(lam), float(U)
        self._lu = _sparse_lu(gen, self.lam, self.U)
        self._real = self.lam.imag == 0.0
        k = gen.rank
        if k:
            self._JL = self._jsolve(gen.left)                          # J^-1 L, (n, k)
            self._C = sla.lu_factor(np.eye(k) - self.U * (gen.right @ self._JL), check_finite=False)
            if not np.all(np.isfinite(self._C[0])) or np.min(np.abs(np.diag(self._C[0]))) == 0.0:
                raise AnalysisInputError(f"lam I - U A is singular at lam={lam}, U={U}")
        self._JhRh = None
        self._cols = None

    def _jsolve(self, X, trans="N"):
        X = np.asarray(X)
        if self._real and np.iscomplexobj(X):
            return self._jsolve(X.real, trans) + 1j * self._jsolve(X.imag, trans)
        return self._lu.solve(np.ascontiguousarray(X, dtype=float if self._real else complex), trans=trans)

    def solve(self, X: np.ndarray) -> np.ndarray:
        """R(lam) X = J^-1 X + U J^-1 L C^-1 R J^-1 X for X (n,) or (n, c), J = lam I - U S."""
        Y = self._jsolve(X)
        if not self.gen.rank:
            return Y
        return Y + self.U * (self._JL @ sla.lu_solve(self._C, self.gen.right @ Y, check_finite=False))

    def solve_h(self, X: np.ndarray) -> np.ndarray:
        """R(lam)^H X = J^-H X + U J^-H R^H C^-H L^H J^-H X for X (n,) or (n, c)."""
        Y = self._jsolve(X, trans="H")
        if not self.gen.rank:
            return Y
        if self._JhRh is None:
            self._JhRh = self._jsolve(self.gen.right.conj().T, trans="H")
        t = sla.lu_solve(self._C, self.gen.left.conj().T @ Y, trans=2, check_finite=False)
        return Y + self.U * (self._JhRh @ t)

    def input_columns(self) -> np.ndarray:
        """R(lam) L_B, (n, k_B), computed once."""
        if self._cols is None:
            g = self.gen
            if g.rank and g._input_is_left:
                # R L = J^-1 L + U J^-1 L C^-1 R J^-1 L = J^-1 L C^-1 (C + U R J^-1 L) = J^-1 L C^-1
                self._cols = sla.lu_solve(self._C, self._JL.T, trans=1, check_finite=False).T
            else:
                self._cols = self.solve(g.input_left)
        return self._cols


class ProjectedResolvent:
    """P(lam) = X (lam I - U A)^-1 L_B (r, k_B) and dP/dlam for fixed rows X (r, n).

    On the shifted-nilpotent structure the moments [X; R] N^j [L, L_B] are
    computed once and every evaluation is O(p r k_B) (module docstring);
    otherwise each evaluation is one sparse LU. The vectors of an eigenpair
    follow with one batched G-solve each (:meth:`right`, :meth:`left`).
    """

    def __init__(self, gen: StructuredGenerator, X: np.ndarray):
        X = np.asarray(X)
        if X.ndim != 2 or X.shape[1] != gen.n:
            raise AnalysisInputError(f"projection rows X must have shape (r, {gen.n}), got {X.shape}")
        self.gen, self.X = gen, X
        self._r, self._k = X.shape[0], gen.rank
        self._moments = self._build_moments() if gen.shifted_nilpotent else None
        self._last = None
        self._h = None
        self._cache = {}
        self._normA = None

    def _build_moments(self):
        # moments of the scaled N / s: M_j / s^j (finite where M_j = X N^j Y overflows)
        g = self.gen
        N = g._nilpotent.Ns
        cols = g.left if g._input_is_left else np.hstack([g.left, g.input_left])
        rows = np.vstack([self.X, g.right])
        Yj = sp.csr_matrix(cols) if np.count_nonzero(cols) < 0.25 * cols.size else cols
        M = []
        for _ in range(g.n):
            M.append(np.asarray(rows @ Yj) if not sp.issparse(Yj) else np.asarray((Yj.T @ rows.T).T))
            Yj = N @ Yj
            if (Yj.nnz if sp.issparse(Yj) else np.count_nonzero(Yj)) == 0:
                break
        M = np.array(M)                                   # (p, r + k, c)
        scale = np.abs(M).reshape(M.shape[0], -1).max(axis=1)
        return M.reshape(M.shape[0], -1), M.shape[1:], scale

    def _H_many(self, mu):
        # X G Y and d/dmu (m, r + k, c) for the stacked rows [X; R] and columns [L, L_B] at
        # several mu (m,), and where the moment sum would amplify round-off (m,) bool
        M, shape, scale = self._moments
        p = M.shape[0]
        nil = self.gen._nilpotent
        t = 1.0 / (mu - nil.a)
        ts = t * nil.scale
        # t^(j+1) s^j, the weight of the scaled moment M_j / s^j (exact power-of-two scaling)
        w = np.cumprod(np.broadcast_to(ts[:, None], (mu.size, p)), axis=1) * (1.0 / nil.scale)
        dw = -np.arange(1, p + 1) * w * t[:, None]                           # d (t^(j+1)) / dmu s^j
        H = (w.real @ M + 1j * (w.imag @ M)).reshape(mu.size, *shape)        # real moments
        dH = (dw.real @ M + 1j * (dw.imag @ M)).reshape(mu.size, *shape)
        # amplification above the limit, or a sum that is not finite: the sparse-LU path
        good = np.abs(w) @ scale <= MOMENT_AMPLIFICATION_MAX * np.maximum(np.abs(H).max(axis=(1, 2)), 1e-300)
        good &= np.isfinite(H).all(axis=(1, 2)) & np.isfinite(dH).all(axis=(1, 2))
        return H, dH, ~good

    def _H(self, mu):
        H, dH, bad = self._H_many(np.array([complex(mu)]))
        return None if bad[0] else (H[0], dH[0])

    def _blocks(self, lam, U):
        # Woodbury pieces at mu = lam/U (cached: a converged eigenvalue is evaluated again for its vectors)
        key = (complex(lam), float(U))
        if key not in self._cache:
            if len(self._cache) >= 32:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = self._blocks_at(*key)
        return self._cache[key]

    def _blocks_at(self, lam, U):
        # H_XL, H_RL, H_XB, H_RB and their mu-derivatives; the capacitance matrix is C = I - H_RL
        mu = lam / U
        r, k = self._r, self._k
        out = self._H(mu) if self._moments is not None else None
        if out is None:
            return None
        H, dH = out
        kb = 0 if self.gen._input_is_left else self.gen.input_left.shape[1]
        if self.gen._input_is_left:
            XL, RL, XB, RB = H[:r], H[r:], H[:r], H[r:]
            dXL, dRL, dXB, dRB = dH[:r], dH[r:], dH[:r], dH[r:]
        else:
            XL, RL, XB, RB = H[:r, :k], H[r:, :k], H[:r, k:k + kb], H[r:, k:k + kb]
            dXL, dRL, dXB, dRB = dH[:r, :k], dH[r:, :k], dH[:r, k:k + kb], dH[r:, k:k + kb]
        return XL, RL, XB, RB, dXL, dRL, dXB, dRB

    def __call__(self, lam: complex, U: float) -> tuple[np.ndarray, np.ndarray]:
        """(P, dP/dlam) at lam [1/s], speed U [m/s] > 0, each (r, k_B)."""
        lam, U = complex(lam), float(U)
        b = self._blocks(lam, U)
        if b is None:
            res = self._resolvent(lam, U)
            Z = res.input_columns()
            return self.X @ Z, -(self.X @ res.solve(Z))
        XL, RL, XB, RB, dXL, dRL, dXB, dRB = b
        if self._k and self.gen._input_is_left:
            # L_B = L: P = XL + XL C^-1 RL = XL C^-1, dP = (dXL + P dRL) C^-1
            Ct = (np.eye(self._k) - RL).T
            P = np.linalg.solve(Ct, XL.T).T
            dP = np.linalg.solve(Ct, (dXL + P @ dRL).T).T
        elif self._k:
            C = np.eye(self._k) - RL
            CiRB = np.linalg.solve(C, RB)
            XLCi = np.linalg.solve(C.T, XL.T).T
            P = XB + XL @ CiRB
            dP = dXB + dXL @ CiRB + XLCi @ dRL @ CiRB + XLCi @ dRB
        else:
            P, dP = XB, dXB
        return P / U, dP / U**2

    def many(self, lam, U: float) -> tuple[np.ndarray, np.ndarray]:
        """(P, dP/dlam) for several lam (m,) at one speed U > 0, each (m, r, k_B).

        The same values as calling the object per lam; the moment sums and the k x k
        Woodbury solves of all lam are done as stacked array operations.
        """
        lam = np.atleast_1d(np.asarray(lam, dtype=complex))
        U = float(U)
        r, k, g = self._r, self._k, self.gen
        if self._moments is None or not (k and g._input_is_left):
            out = [self(l, U) for l in lam]
            return np.array([o[0] for o in out]), np.array([o[1] for o in out])
        H, dH, bad = self._H_many(lam / U)
        # L_B = L: P = XL C^-1, dP = (dXL + P dRL) C^-1 with C = I - RL (as in __call__)
        Ct = np.swapaxes(np.eye(k) - H[:, r:], 1, 2)
        P = np.swapaxes(np.linalg.solve(Ct, np.swapaxes(H[:, :r], 1, 2)), 1, 2)
        dP = np.swapaxes(np.linalg.solve(Ct, np.swapaxes(dH[:, :r] + P @ dH[:, r:], 1, 2)), 1, 2)
        for j in np.flatnonzero(bad):
            P[j], dP[j] = self(lam[j], U)
        return P / U, dP / U**2

    def _resolvent(self, lam, U):
        if self._last is None or self._last.lam != lam or self._last.U != U:
            self._last = ShiftedResolvent(self.gen, lam, U)
        return self._last

    def right(self, lam, U: float, s: np.ndarray) -> np.ndarray:
        """(lam_j I - U A)^-1 L_B s_j for lam (c,), s (k_B, c); returns (n, c)."""
        return self._vectors(lam, U, s, herm=False)

    def left(self, lam, U: float, c: np.ndarray) -> np.ndarray:
        """(lam_j I - U A)^-H X^H c_j for lam (c,), c (r, c); returns (n, c)."""
        return self._vectors(lam, U, c, herm=True)

    def _vectors(self, lam, U, s, herm):
        # right: G (L_B s + L C^-1 H_RB s);  left: G^H (X^H c + R^H C^-H H_XL^H c)   (Woodbury)
        lam = np.atleast_1d(np.asarray(lam, dtype=complex))
        s = np.asarray(s, dtype=complex).reshape(-1, lam.size)
        g, U, k = self.gen, float(U), self._k
        if self._h is None:
            self._h = (self.X.conj().T.copy(), g.right.conj().T.copy())
        base, corr = (self._h[0], self._h[1]) if herm else (g.input_left, g.left)
        if not herm and k and g._input_is_left:
            base = None
        t = np.zeros((k, lam.size), complex)
        moment = np.zeros(lam.size, bool)
        if self._moments is not None:
            r = self._r
            H, _, bad = self._H_many(lam / U)
            moment = ~bad
            if k:
                C = np.eye(k) - H[:, r:, :k]                                  # (m, k, k)
                sc = s.T[..., None]
                if herm:
                    rhs = np.conj(np.swapaxes(H[:, :r, :k], 1, 2)) @ sc       # H_XL^H c
                    t = np.linalg.solve(np.conj(np.swapaxes(C, 1, 2)), rhs)[..., 0].T
                elif g._input_is_left:
                    # L_B = L: L s + L C^-1 RL s = L C^-1 s, without the cancelling sum
                    t = np.linalg.solve(C, sc)[..., 0].T
                else:
                    t = np.linalg.solve(C, H[:, r:, k:] @ sc)[..., 0].T
        out = np.empty((g.n, lam.size), complex)
        ok = np.flatnonzero(moment)
        if ok.size:
            Y = (0.0 if base is None else base @ s[:, ok]) + (corr @ t[:, ok] if k else 0.0)
            out[:, ok] = g.g_solve(lam[ok] / U, Y, herm=herm) / U
        for j in np.flatnonzero(~moment):
            res = self._resolvent(lam[j], U)
            out[:, j] = res.solve_h(self._h[0] @ s[:, j]) if herm else res.input_columns() @ s[:, j]
        return self._refine(lam, U, out, self._h[0] @ s if herm else g.input_left @ s, herm)

    def _refine(self, lam, U, x, rhs, herm):
        # Woodbury loses digits where lam I - U A is far from normal (far left of the structural
        # range): check the backward error of every column and refine the poor ones (sparse LU)
        g = self.gen
        if self._normA is None:
            self._normA = g.norm_A()
        for _ in range(3):
            Ax = g.rmatvec(x) if herm else g.matvec(x)
            r = rhs - ((np.conj(lam) if herm else lam) * x - U * Ax)
            scale = (np.abs(lam) + U * self._normA) * np.linalg.norm(x, axis=0) + np.linalg.norm(rhs, axis=0)
            bad = np.flatnonzero(np.linalg.norm(r, axis=0) > BACKWARD_ERROR_MAX * scale)
            if not bad.size:
                return x
            for j in bad:
                res = self._resolvent(lam[j], U)
                x[:, j] += res.solve_h(r[:, j]) if herm else res.solve(r[:, j])
        return x
