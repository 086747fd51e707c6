"""Right/left generalized eigenpairs of the descriptor pencil, normalized by Eq. (22).

    L V = E V Lam,   W^H L = Lam W^H E,   W^H E V = I          (Eq. 22)

Two paths give the same normalized pairs:

* :func:`eig_dense` solves the whole pencil (LAPACK, via E^-1 L when E is
  well conditioned, else QZ) and biorthonormalizes; clusters of (nearly)
  equal eigenvalues are biorthonormalized blockwise.
* :class:`TargetedSolver` finds only eigenpairs near given targets by Newton
  iteration on the structural Schur complement (an n_q x n_q nonlinear
  eigenproblem, wake eliminated exactly through a Schur form of A1 computed
  once):

      T(lam) = lam^2 M_e + lam C_e + K_e - U^2 C1 (lam I - U A1)^-1 B1 (U Nq1 + lam Nv)

  and then rebuilds the full right and left descriptor eigenvectors. This is
  the path for large full-order wakes, where dense eig at every speed is slow.
  The wake is eliminated either through a complex Schur form of A1 (dense,
  O(n_w^3) once, the reference) or, given the structured form A1 = S + L R,
  B1 = L_B R_B (:mod:`analyses.structured`), through projected resolvents
  whose cost per evaluation does not grow with n_w beyond O(n_w (k + k_B))
  setup; the pencil is then applied, never assembled
  (:mod:`analyses.structured_pencil`).

Residuals are backward errors, reported per solve (:class:`Residuals`).
:func:`phase_gauge` applies the phase convention of Eq. (79).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg as sla
from scipy.sparse.csgraph import connected_components

from analyses.descriptor import Primitives, assemble, effective_structure
from analyses.errors import AnalysisFailure, AnalysisInputError
from analyses.structured import StructuredGenerator
from analyses.structured_pencil import StructuredPencil

__all__ = [
    "Residuals",
    "EigenResult",
    "residuals",
    "residuals_from_products",
    "DeferredResiduals",
    "biorthonormalize",
    "eig_dense",
    "DenseEigenSolver",
    "phase_gauge",
    "TargetedSolver",
    "bordered_newton",
]


@dataclass(frozen=True)
class Residuals:
    """Eq. (22) verification metrics for a set of eigenpairs (all dimensionless).

    right : max_j ||L v_j - lam_j E v_j|| / ((||L|| + |lam_j| ||E||) ||v_j||)
    left : max_j ||w_j^H L - lam_j w_j^H E|| / ((||L|| + |lam_j| ||E||) ||w_j||)
    biorth : max_ij |w_i^H E v_j - delta_ij| / (||w_i|| ||E|| ||v_j||)
    biorth_abs : max_ij |w_i^H E v_j - delta_ij|

    Vector norms are 2-norms; matrix norms are Frobenius norms (cheap for the
    large full-order pencils, and an upper bound of the 2-norm, so the
    relative residuals are never overstated by more than sqrt(n)).
    """

    right: float
    left: float
    biorth: float
    biorth_abs: float

    def max(self) -> float:
        """Largest of the relative residuals (right, left, biorth)."""
        return max(self.right, self.left, self.biorth)


@dataclass(frozen=True, eq=False)
class EigenResult:
    """Normalized eigenpairs: eigenvalues (k,) [1/s], right and left (n, k), W^H E V = I."""

    eigenvalues: np.ndarray
    right: np.ndarray
    left: np.ndarray
    residuals: "Residuals | DeferredResiduals"   # DeferredResiduals: computed when read (DenseEigenSolver)

    def __len__(self) -> int:
        return self.eigenvalues.size

    def take(self, idx) -> "EigenResult":
        """Subset of pairs (residuals are kept from the parent set)."""
        idx = np.asarray(idx, dtype=int)
        return EigenResult(self.eigenvalues[idx], self.right[:, idx], self.left[:, idx], self.residuals)


def residuals(E: np.ndarray, L: np.ndarray, lam: np.ndarray, V: np.ndarray, W: np.ndarray) -> Residuals:
    """Backward-error residuals of Eq. (22) for eigenpairs (lam, V, W); see :class:`Residuals`."""
    lam = np.asarray(lam)
    if lam.size == 0:
        return Residuals(0.0, 0.0, 0.0, 0.0)
    return residuals_from_products(np.linalg.norm(E), np.linalg.norm(L), lam, V, W,
                                   E @ V, L @ V, E.conj().T @ W, L.conj().T @ W)


def residuals_from_products(norm_E: float, norm_L: float, lam: np.ndarray, V: np.ndarray, W: np.ndarray,
                            EV: np.ndarray, LV: np.ndarray, EhW: np.ndarray, LhW: np.ndarray) -> Residuals:
    """:func:`residuals` from Frobenius norms and the products E V, L V, E^H W, L^H W (n, k).

    For pencils that are applied rather than stored (e.g. a structured wake block).
    """
    lam = np.asarray(lam)
    if lam.size == 0:
        return Residuals(0.0, 0.0, 0.0, 0.0)
    scale = norm_L + np.abs(lam) * norm_E
    r = np.linalg.norm(LV - EV * lam, axis=0) / (scale * np.linalg.norm(V, axis=0))
    l = np.linalg.norm(LhW - EhW * np.conj(lam), axis=0) / (scale * np.linalg.norm(W, axis=0))
    G = W.conj().T @ EV - np.eye(lam.size)
    Gr = np.abs(G) / (np.outer(np.linalg.norm(W, axis=0), np.linalg.norm(V, axis=0)) * norm_E)
    return Residuals(float(r.max()), float(l.max()), float(Gr.max()), float(np.abs(G).max()))


class DeferredResiduals:
    """:class:`Residuals` computed on first access (same values; attributes and ``max()`` alike).

    The dense tracking solves the pencil at every step but reads the residuals only for
    reports (``zfold flutter``); the flutter map never does. Holds the pencil's L (a copy),
    the pairs and the products' inputs until then.
    """

    __slots__ = ("_args", "_value")

    def __init__(self, norm_E: float, E: np.ndarray, EH: np.ndarray, L: np.ndarray, lam: np.ndarray,
                 V: np.ndarray, W: np.ndarray):
        self._args, self._value = (norm_E, E, EH, np.array(L), lam, V, W), None

    def value(self) -> Residuals:
        """The :class:`Residuals` (computed once)."""
        if self._value is None:
            norm_E, E, EH, L, lam, V, W = self._args
            self._value = (Residuals(0.0, 0.0, 0.0, 0.0) if np.size(lam) == 0 else
                           residuals_from_products(norm_E, np.linalg.norm(L), lam, V, W,
                                                   E @ V, L @ V, EH @ W, L.conj().T @ W))
            self._args = None
        return self._value

    right = property(lambda self: self.value().right)
    left = property(lambda self: self.value().left)
    biorth = property(lambda self: self.value().biorth)
    biorth_abs = property(lambda self: self.value().biorth_abs)

    def max(self) -> float:
        """Largest of the relative residuals (right, left, biorth)."""
        return self.value().max()

    def __eq__(self, other):
        other = other.value() if isinstance(other, DeferredResiduals) else other
        return self.value() == other if isinstance(other, Residuals) else NotImplemented

    __hash__ = None

    def __repr__(self) -> str:
        return repr(self.value())


def _gauge_right(V: np.ndarray) -> np.ndarray:
    # unit 2-norm, largest-modulus entry real positive: a deterministic gauge before Eq. (79)
    V = V / np.linalg.norm(V, axis=0)
    k = np.argmax(np.abs(V), axis=0)
    ph = V[k, np.arange(V.shape[1])]
    return V * (np.abs(ph) / ph)


def biorthonormalize(E: np.ndarray, lam: np.ndarray, V: np.ndarray, W: np.ndarray,
                     *, cluster_tol: float = 1e-8) -> tuple[np.ndarray, np.ndarray]:
    """Scale left vectors so that W^H E V = I (Eq. 22); right vectors get unit norm.

    Eigenvalues closer than cluster_tol * max(1, |lam|) form a cluster whose
    left vectors are replaced by W_c S_c^-H with S_c = W_c^H E V_c, which makes
    the block identity even inside a repeated (semisimple) eigenvalue.
    """
    V = _gauge_right(np.asarray(V, dtype=complex))
    W = np.asarray(W, dtype=complex).copy()
    k = lam.size
    if k == 0:
        return V, W
    scale = np.maximum(1.0, np.abs(lam))
    close = np.abs(lam[:, None] - lam[None, :]) <= cluster_tol * np.maximum(scale[:, None], scale[None, :])
    if np.count_nonzero(close) == k:  # no two eigenvalues within the tolerance: k singleton clusters
        n_c, comp = k, np.arange(k)
    else:
        n_c, comp = connected_components(close, directed=False)
    EV = E @ V
    if n_c == k:  # singletons only (the usual case): one vectorized scaling
        S = np.einsum("ij,ij->j", W.conj(), EV)
        if np.any(S == 0):
            raise AnalysisInputError(f"eigenvalue {lam[np.flatnonzero(S == 0)[0]]} has w^H E v = 0 "
                                     "(infinite or defective)")
        return V, W / np.conj(S)
    for c in range(n_c):
        idx = np.flatnonzero(comp == c)
        S = W[:, idx].conj().T @ EV[:, idx]
        if idx.size == 1:
            if S[0, 0] == 0:
                raise AnalysisInputError(f"eigenvalue {lam[idx[0]]} has w^H E v = 0 (infinite or defective)")
            W[:, idx] = W[:, idx] / np.conj(S[0, 0])
        else:
            try:
                W[:, idx] = np.linalg.solve(S, W[:, idx].conj().T).conj().T
            except np.linalg.LinAlgError:
                raise AnalysisInputError(f"eigenvalue cluster near {lam[idx[0]]} is defective: "
                                         "W^H E V = I is not attainable") from None
    return V, W


def _check_pencil(E, L):
    E, L = np.asarray(E), np.asarray(L)
    if E.ndim != 2 or E.shape[0] != E.shape[1] or L.shape != E.shape:
        raise AnalysisInputError(f"E {E.shape} and L {L.shape} must be equal square matrices")
    return E, L


def eig_dense(E: np.ndarray, L: np.ndarray, *, select=None, method: str = "auto",
              cluster_tol: float = 1e-8) -> EigenResult:
    """All finite eigenpairs of L v = lam E v, normalized by Eq. (22).

    Parameters
    ----------
    E, L : (n, n) pencil.
    select : optional callable lam (k,) -> boolean mask or index array; only the
        selected pairs are normalized and returned (residuals on them only).
    method : 'standard' (eig of E^-1 L, left vectors mapped back by E^-H),
        'qz' (generalized QZ) or 'auto' (standard when the LAPACK 1-norm
        condition estimate of E is below 1e8).
    """
    E, L = _check_pencil(E, L)
    if method in ("auto", "standard"):
        with warnings.catch_warnings():
            # a singular E is legitimate (algebraic constraints): 'auto' then switches to QZ
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            lu = sla.lu_factor(E, check_finite=False)
        if method == "auto":
            gecon = sla.get_lapack_funcs("gecon", (lu[0],))
            rcond, _ = gecon(lu[0], np.linalg.norm(E, 1), norm="1")
            method = "standard" if rcond > 1e-8 else "qz"
    if method == "standard":
        A = sla.lu_solve(lu, L)
        lam, Y, V = sla.eig(A, left=True, right=True)
        W = None
    elif method == "qz":
        lam, W, V = sla.eig(L, E, left=True, right=True)
        Y = None
    else:
        raise AnalysisInputError(f"unknown eig method {method!r}; use 'auto', 'standard' or 'qz'")
    finite = np.isfinite(lam)
    idx = np.flatnonzero(finite)
    if select is not None:
        m = np.asarray(select(lam[idx]))
        idx = idx[m] if m.dtype == bool else idx[m.astype(int)]
    lam = lam[idx]
    V = V[:, idx]
    if W is None:
        W = sla.lu_solve(lu, Y[:, idx], trans=2)  # w = E^-H y
    else:
        W = W[:, idx]
    V, W = biorthonormalize(E, lam, V, W, cluster_tol=cluster_tol)
    return EigenResult(lam, V, W, residuals(E, L, lam, V, W))


def _complex_columns(lam: np.ndarray, idx: np.ndarray, *vins: np.ndarray) -> tuple[np.ndarray, ...]:
    """Columns idx of the complex eigenvectors from LAPACK's real storage of conjugate pairs.

    The same values as scipy's ``_make_complex_eigvecs`` (column i of a pair holds Re v_i,
    column i+1 holds Im v_i, and v_i+1 = conj v_i), built for the selected columns only,
    for each of `vins` (right and left vectors share the pairing); real (as scipy's) when
    the whole spectrum is real.
    """
    if not lam.imag.any():   # a real spectrum: scipy returns the real vectors
        return tuple(v[:, idx] for v in vins)
    first = lam.imag > 0
    first[:-1] |= lam.imag[1:] < 0          # scipy's guard for a LAPACK sign quirk (same test)
    second = np.zeros_like(first)
    second[1:] = first[:-1]
    second &= ~first
    src = np.arange(lam.size)
    src[second] -= 1                        # column holding the real part
    f, sc = first[idx], second[idx]
    re_cols, im_cols = src[idx], np.minimum(src[idx] + 1, lam.size - 1)
    zero = ~(f | sc)
    out = []
    for v in vins:
        c = np.empty((v.shape[0], idx.size), dtype=complex, order="F")   # scipy's layout (sums alike)
        c.real = v[:, re_cols]
        im = v[:, im_cols]
        im[:, sc] = -im[:, sc]
        im[:, zero] = 0.0
        c.imag = im
        out.append(c)
    return tuple(out)


class DenseEigenSolver:
    """:func:`eig_dense` for many L with one E: the factorization of E and the LAPACK setup kept.

    ``DenseEigenSolver(E).solve(L, select)`` returns the pairs of
    ``eig_dense(E, L, select=select)`` bit for bit (the same LU of E, condition test,
    LAPACK driver and work size, normalization and residuals); what is saved is the
    per-call setup (a factorization and condition estimate of E, the workspace query
    and argument checks of ``scipy.linalg.lu_solve`` / ``eig``, the norm of E) and the
    residuals until they are read (:class:`DeferredResiduals`): 0.25 ms instead of
    0.5 ms for the 26-state pencil of the flutter map. Used by the dense tracking
    (:class:`analyses.tracking.Stepper`), whose E does not depend on speed.
    """

    def __init__(self, E: np.ndarray, *, cluster_tol: float = 1e-8):
        E = np.asarray(E)
        _check_pencil(E, E)
        self.E, self.cluster_tol = E, cluster_tol
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            self._lu = sla.lu_factor(E, check_finite=False)
        gecon = sla.get_lapack_funcs("gecon", (self._lu[0],))
        rcond, _ = gecon(self._lu[0], np.linalg.norm(E, 1), norm="1")
        self.standard = bool(rcond > 1e-8)   # eig_dense's 'auto' choice
        self._norm_E = np.linalg.norm(E)
        self._EH = E.conj().T
        self._geev = self._lwork = self._getrs = self._zgetrs = self._lu_complex = None

    def solve(self, L: np.ndarray, *, select=None) -> EigenResult:
        """All finite (or the selected) eigenpairs of L v = lam E v, normalized by Eq. (22)."""
        E = self.E
        L = np.asarray(L)
        if L.shape != E.shape:
            raise AnalysisInputError(f"E {E.shape} and L {L.shape} must be equal square matrices")
        if not self.standard or np.iscomplexobj(L) or np.iscomplexobj(E):
            return eig_dense(E, L, select=select, cluster_tol=self.cluster_tol)
        if self._geev is None:
            from scipy.linalg.lapack import _compute_lwork

            lu = self._lu[0]
            self._getrs = sla.get_lapack_funcs("getrs", (lu,))
            self._zgetrs = sla.get_lapack_funcs("getrs", (lu, np.zeros(1, complex)))
            self._lu_complex = lu.astype(complex)
            self._geev, geev_lwork = sla.get_lapack_funcs(("geev", "geev_lwork"), (lu,))
            self._lwork = _compute_lwork(geev_lwork, lu.shape[0], compute_vl=True, compute_vr=True)
        # the LAPACK calls of scipy.linalg.lu_solve / eig, without their per-call setup
        if not np.all(np.isfinite(L)):
            raise ValueError("array must not contain infs or NaNs")
        A, info = self._getrs(self._lu[0], self._lu[1], L, trans=0)
        if info != 0 or not np.all(np.isfinite(A)):
            raise ValueError("E^-1 L is not finite")   # as scipy.linalg.lu_solve / eig
        wr, wi, Y, V, info = self._geev(A, lwork=self._lwork, compute_vl=True, compute_vr=True,
                                        overwrite_a=True)
        if info != 0:
            raise np.linalg.LinAlgError(f"eig algorithm (geev) failed (info={info})")
        lam = wr + np.array(1j, dtype="F") * wi
        idx = np.flatnonzero(np.isfinite(lam))
        if select is not None:
            m = np.asarray(select(lam[idx]))
            idx = idx[m] if m.dtype == bool else idx[m.astype(int)]
        V, Y = _complex_columns(lam, idx, V, Y)
        lam = lam[idx]
        getrs, lu = (self._zgetrs, self._lu_complex) if np.iscomplexobj(Y) else (self._getrs, self._lu[0])
        W, info = getrs(lu, self._lu[1], Y, trans=2)  # w = E^-H y
        if info != 0:
            raise ValueError(f"illegal value in argument {-info} of getrs")
        V, W = biorthonormalize(E, lam, V, W, cluster_tol=self.cluster_tol)
        return EigenResult(lam, V, W, DeferredResiduals(self._norm_E, E, self._EH, L, lam, V, W))


def phase_gauge(E: np.ndarray, v_prev: np.ndarray, w_prev: np.ndarray,
                v_new: np.ndarray, w_new: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (79): rotate matched pairs so that (w_prev)^H E v_new is real positive.

    All vector arguments are (n,) or (n, k) (columns matched pairwise). A common
    phase factor is applied to v_new and w_new, so w_new^H E v_new is unchanged.
    """
    s = np.sum(np.conj(w_prev) * (E @ v_new), axis=0)
    ph = np.exp(-1j * np.angle(s))
    return v_new * ph, w_new * ph


def bordered_newton(evaluate, lam0, X0, C, *, tol: float = 1e-14, maxiter: int = 50,
                    floor: float | None = 1e-10, inner: str = "dot"):
    """Newton's method on the bordered systems [T(lam_j) x_j = 0, c_j^H x_j = 1], j = 1..m, together.

    Each step solves, per active j,

        [ T(lam)   T'(lam) x ] [dx  ]     [ T(lam) x    ]
        [ c^H      0         ] [dlam] = - [ c^H x - 1   ]

    evaluate(lam, X, idx) -> (T, TX, dTX) : for the active rows idx (lam = lam[idx], (k,);
        X = X[idx], (k, n)) the stacks T(lam_j) (k, n, n), T(lam_j) x_j (k, n) and T'(lam_j) x_j (k, n).
    lam0 : (m,) start values; X0 : (m, n) start vectors; C : (m, n) border vectors.
    tol : converged at |dlam| / max(1, |lam|) <= tol.
    floor : also converged when the step is at most `floor` and no longer halves (the rounding
        floor of an ill-conditioned eigenvalue); None: only `tol`.
    inner : how c^H x is formed: 'dot' (one BLAS product per row) or 'sum' (the elementwise
        products summed, one stacked operation); the same value, rounded differently.

    Returns (lam (m,), X (m, n), converged (m,) bool); a row stops iterating once converged.
    """
    lam = np.array(lam0, dtype=complex).ravel()
    X = np.array(X0, dtype=complex).reshape(lam.size, -1)
    Ch = np.asarray(C).conj().reshape(X.shape)
    if inner not in ("dot", "sum"):
        raise AnalysisInputError(f"inner: expected 'dot' or 'sum', got {inner!r}")
    m, n = X.shape
    ok = np.zeros(m, bool)
    step_prev = np.full(m, np.inf)
    idx = np.arange(m)
    for _ in range(maxiter):
        x = X[idx]
        T, TX, dTX = evaluate(lam[idx], x, idx)
        J = np.zeros((idx.size, n + 1, n + 1), complex)
        J[:, :n, :n], J[:, :n, n], J[:, n, :n] = T, dTX, Ch[idx]
        if inner == "sum":
            border = np.sum(Ch[idx] * x, axis=1) - 1.0
        else:
            border = np.array([Ch[i] @ X[i] for i in idx]) - 1.0
        rhs = -np.concatenate([TX, border[:, None]], axis=1)
        d = np.linalg.solve(J, rhs[..., None])[..., 0]
        X[idx] += d[:, :n]
        lam[idx] += d[:, n]
        step = np.abs(d[:, n]) / np.maximum(1.0, np.abs(lam[idx]))
        conv = step <= tol
        if floor is not None:
            conv |= (step <= floor) & (step >= 0.5 * step_prev[idx])
        ok[idx[conv]] = True
        step_prev[idx] = step
        idx = idx[~conv]
        if not idx.size:
            break
    return lam, X, ok


class TargetedSolver:
    """Eigenpairs near targets via the structural Schur complement T(lam) (n_q x n_q).

    Dense wake (default): the complex Schur form A1 = Q S Q^H is computed once
    (A1 does not depend on speed), so every evaluation of T(lam) costs one
    triangular solve with n_q right-hand sides instead of a factorization of
    the full pencil.

    Structured wake (``generator``): with A1 = S + L R, B1 = L_B R_B,

        T(lam) = lam^2 M_e + lam C_e + K_e - U^2 P(lam) (U R_B Nq1 + lam R_B Nv),
        T'(lam) = 2 lam M_e + C_e - U^2 (P'(lam) (U R_B Nq1 + lam R_B Nv) + P(lam) R_B Nv),

    with P(lam) = C1 (lam I - U A1)^-1 L_B (n_q x k_B) from
    :class:`analyses.structured.ProjectedResolvent`; no n_w x n_w array is
    formed or factored, the pencil is applied through
    :class:`analyses.structured_pencil.StructuredPencil` (E sparse).

    Newton's method on the bordered system [T(lam) x = 0, c^H x = 1] (:func:`bordered_newton`) gives
    (lam, x); the left null vector y of T(lam) follows from an SVD. The
    descriptor vectors are rebuilt from the block rows of Eq. (21):

        v = [x, lam x, U (lam I - U A1)^-1 B1 (U Nq1 + lam Nv) x]
        w = [conj(lam) M_e^H y + C_e^H y - U (B1 Nv)^H w_z, y, w_z],
        w_z = U (lam I - U A1)^-H C1^H y

    and normalized by Eq. (22) (w^H E v equals y^H T'(lam) x before scaling).

    Parameters
    ----------
    prims : primitive set (full-order or reduced wake).
    generator : optional StructuredGenerator of prims.A1, prims.B1 (checked by
        random probes); selects the structured path.
    """

    def __init__(self, prims: Primitives, generator: StructuredGenerator | None = None):
        self.prims = prims
        self.generator = generator
        p = prims
        if generator is not None:
            self.pencil = StructuredPencil(p, generator)
            self._proj = generator.projected(p.C1)
            return
        self.pencil = None
        if p.n_w and np.isrealobj(p.A1):
            # real Schur form then rotation to complex triangular: ~3x cheaper than zgees
            S, Q = sla.rsf2csf(*sla.schur(p.A1, output="real"))
        elif p.n_w:
            S, Q = sla.schur(p.A1, output="complex")
        else:
            S, Q = np.zeros((0, 0), complex), np.zeros((0, 0), complex)
        self._S, self._Q = S, Q
        self._Ct = p.C1 @ Q                 # (n_q, n_w)
        self._Bq = Q.conj().T @ (p.B1 @ p.Nq1)  # (n_w, n_q)
        self._Bv = Q.conj().T @ (p.B1 @ p.Nv)   # (n_w, n_q)
        self._Ct_h = self._Ct.conj().T
        self._cache_U, self._work, self._diag = None, None, None

    @property
    def structured(self) -> bool:
        """True on the structured-wake path."""
        return self.generator is not None

    def _res(self, lam, U, X, trans="N"):
        # R X = (lam I - U S)^-1 X (trans='C': (lam I - U S)^-H X), triangular. The matrix
        # -U S is kept per speed and only its diagonal is shifted, so no n_w x n_w array is
        # rebuilt per evaluation.
        if X.shape[0] == 0:
            return X
        if self._cache_U != U:
            self._work = -U * self._S
            self._diag = np.diag(self._work).copy()
            self._cache_U = U
        idx = np.diag_indices_from(self._work)
        self._work[idx] = self._diag + lam
        return sla.solve_triangular(self._work, X, trans=trans, check_finite=False)

    def _T(self, lam, U, eff):
        Me, Ce, Ke = eff
        if self.structured:
            pen = self.pencil
            if U == 0.0:   # no wake coupling at rest: U^2 C1 (lam I)^-1 B1 (...) = 0
                return lam**2 * Me + lam * Ce + Ke, None
            P, dP = self._proj(lam, U)
            G = U * pen.Gq + lam * pen.Gv
            return lam**2 * Me + lam * Ce + Ke - U**2 * (P @ G), (P, dP, G)
        Y1 = self._res(lam, U, U * self._Bq + lam * self._Bv)   # (lam I - U S)^-1 F(lam)
        return lam**2 * Me + lam * Ce + Ke - U**2 * (self._Ct @ Y1), Y1

    def _dT_times(self, lam, U, eff, Y1, x):
        # T'(lam) x; dense path with single-vector solves: d/dlam[R F] = R (F' - R F) = R (Bv - Y1)
        Me, Ce, _ = eff
        if self.structured:
            if Y1 is None:
                return 2 * lam * (Me @ x) + Ce @ x
            P, dP, G = Y1
            return 2 * lam * (Me @ x) + Ce @ x - U**2 * (dP @ (G @ x) + P @ (self.pencil.Gv @ x))
        return 2 * lam * (Me @ x) + Ce @ x - U**2 * (self._Ct @ self._res(lam, U, self._Bv @ x - Y1 @ x))

    def matrices(self, lam: complex, U: float, eff=None) -> tuple[np.ndarray, np.ndarray]:
        """T(lam) and dT/dlam at speed U, each (n_q, n_q)."""
        eff = eff if eff is not None else effective_structure(self.prims, U)
        Me, Ce, _ = eff
        T, Y1 = self._T(lam, U, eff)
        if self.structured:
            if Y1 is None:
                return T, 2 * lam * Me + Ce
            P, dP, G = Y1
            return T, 2 * lam * Me + Ce - U**2 * (dP @ G + P @ self.pencil.Gv)
        Y2 = self._res(lam, U, self._Bv - Y1)
        return T, 2 * lam * Me + Ce - U**2 * (self._Ct @ Y2)

    def _newton(self, sigma, U, eff, tol, maxiter, x0=None):
        lam = complex(sigma)
        first = self._T(lam, U, eff)
        if x0 is None:
            _, _, Vh = np.linalg.svd(first[0])
            x = Vh[-1].conj()
        else:
            x = np.asarray(x0, dtype=complex) / np.linalg.norm(x0)
        pending = [first]

        def evaluate(l, X, idx):
            T, Y1 = pending.pop() if pending else self._T(l[0], U, eff)
            return T[None], (T @ X[0])[None], self._dT_times(l[0], U, eff, Y1, X[0])[None]

        lam, _, ok = bordered_newton(evaluate, [lam], x[None], x[None], tol=tol, maxiter=maxiter)
        return lam[0], bool(ok[0])

    def solve(self, U: float, targets: Sequence[complex], *, guesses: np.ndarray | None = None,
              tol: float = 1e-14, maxiter: int = 50) -> EigenResult:
        """Eigenpairs at speed U [m/s] nearest (by Newton basin) to each target [1/s].

        guesses : optional (n_q, k) initial displacement vectors, one per target
            (e.g. the q-part of the pair at the previous speed); default: the
            smallest singular vector of T(target).

        Returns one normalized pair per target, in target order. Raises
        AnalysisInputError if Newton does not converge from a target or two
        targets converge to the same eigenvalue.
        """
        p = self.prims
        eff = effective_structure(p, U)
        targets = np.atleast_1d(np.asarray(targets, dtype=complex))
        if guesses is not None:
            guesses = np.asarray(guesses)
            if guesses.shape != (p.n_q, targets.size):
                raise AnalysisInputError(f"guesses have shape {guesses.shape}, expected {(p.n_q, targets.size)}")
        if self.structured:
            lam, ok = self._newton_many(targets, U, eff, tol, maxiter, guesses)
            if not ok.all():
                sigma = targets[np.flatnonzero(~ok)[0]]
                raise AnalysisFailure(f"targeted eigen-solve did not converge from target {sigma} at U={U}")
            self._check_distinct(lam, U)
            return self._structured_pairs(lam, U, eff)
        lams = []
        for k, sigma in enumerate(targets):
            lam, ok = self._newton(sigma, U, eff, tol, maxiter, None if guesses is None else guesses[:, k])
            if not ok:
                raise AnalysisFailure(f"targeted eigen-solve did not converge from target {sigma} at U={U}")
            lams.append(lam)
        lam = np.array(lams)
        self._check_distinct(lam, U)
        V, W = map(np.array, zip(*[self._vectors(l, U, eff) for l in lam]))
        V, W = V.T, W.T
        pen = assemble(p, U)
        V, W = biorthonormalize(pen.E, lam, V, W)
        return EigenResult(lam, V, W, residuals(pen.E, pen.L, lam, V, W))

    @staticmethod
    def _check_distinct(lam, U):
        sep = np.abs(lam[:, None] - lam[None, :]) + np.diag(np.full(lam.size, np.inf))
        if lam.size > 1 and sep.min() <= 1e-8 * max(1.0, np.abs(lam).max()):
            raise AnalysisFailure(f"two targets converged to the same eigenvalue at U={U}")

    def _T_many(self, lam, U, eff):
        # structured path: T(lam_j) for several lam (m,), stacked (m, n_q, n_q)
        Me, Ce, Ke = eff
        pen = self.pencil
        l3 = lam[:, None, None]
        T = l3**2 * Me + l3 * Ce + Ke
        if U == 0.0:
            return T, None
        P, dP = self._proj.many(lam, U)
        G = U * pen.Gq + l3 * pen.Gv                                 # (m, k_B, n_q)
        return T - U**2 * (P @ G), (P, dP, G)

    def _newton_many(self, sigma, U, eff, tol, maxiter, X0):
        # bordered_newton for all targets at once (structured path): the evaluations of T,
        # T x and T' x are stacked array operations
        Me, Ce, _ = eff
        lam = np.array(sigma, dtype=complex)
        T, aux = self._T_many(lam, U, eff)
        if X0 is None:
            X = np.linalg.svd(T)[2][:, -1, :].conj()
        else:
            X = np.asarray(X0, dtype=complex).T.copy()
            X /= np.linalg.norm(X, axis=1, keepdims=True)
        pending = [(T, aux)]
        Gv = self.pencil.Gv

        def evaluate(l, x, idx):
            T, aux = pending.pop() if pending else self._T_many(l, U, eff)
            dTx = 2 * l[:, None] * (x @ Me.T) + x @ Ce.T
            if aux is not None:
                P, dP, G = aux
                Gx = np.einsum("mkj,mj->mk", G, x)
                dTx = dTx - U**2 * (np.einsum("mik,mk->mi", dP, Gx) + np.einsum("mik,mk->mi", P, x @ Gv.T))
            return T, np.einsum("mij,mj->mi", T, x), dTx

        lam, _, ok = bordered_newton(evaluate, lam, X, X.copy(), tol=tol, maxiter=maxiter, inner="sum")
        return lam, ok

    def _null_vectors(self, lam, U, eff):
        T, _ = self._T(lam, U, eff)
        Uu, _, Vh = np.linalg.svd(T)
        return Vh[-1].conj(), Uu[:, -1]

    def _vectors(self, lam, U, eff):
        # null vectors of T(lam) from its SVD, then rebuilt descriptor vectors (class docstring)
        p = self.prims
        Me, Ce, Ke = eff
        x, y = self._null_vectors(lam, U, eff)
        z = U * (self._Q @ self._res(lam, U, (U * self._Bq + lam * self._Bv) @ x))
        v = np.concatenate([x, lam * x, z])
        wz = U * (self._Q @ self._res(lam, U, self._Ct_h @ y, trans="C"))
        wq = np.conj(lam) * (Me.conj().T @ y) + Ce.conj().T @ y - U * ((p.B1 @ p.Nv).conj().T @ wz)
        w = np.concatenate([wq, y, wz])
        return v, w

    def _structured_pairs(self, lam, U, eff) -> EigenResult:
        # the same rebuild as _vectors, the wake parts of all pairs in one batched solve each
        pen = self.pencil
        Me, Ce, _ = eff
        Uu, _, Vh = np.linalg.svd(self._T_many(lam, U, eff)[0])
        X, Y = Vh[:, -1, :].conj().T, Uu[:, :, -1].T                 # null vectors, (n_q, k)
        if U == 0.0:
            Z = np.zeros((self.prims.n_w, lam.size), complex)
            Wz = Z.copy()
        else:
            S = (U * pen.Gq) @ X + (pen.Gv @ X) * lam                # R_B (U Nq1 + lam Nv) x
            Z = U * self._proj.right(lam, U, S)
            Wz = U * self._proj.left(lam, U, Y)
        Wq = (Me.conj().T @ Y) * np.conj(lam) + Ce.conj().T @ Y - U * (pen.Gv.conj().T @ (pen._LBh @ Wz))
        V = np.concatenate([X, X * lam, Z])
        W = np.concatenate([Wq, Y, Wz])
        V, W = biorthonormalize(pen.E, lam, V, W)
        return EigenResult(lam, V, W, self.pair_residuals(U, lam, V, W))

    def pair_residuals(self, U: float, lam, V: np.ndarray, W: np.ndarray) -> Residuals:
        """Eq. (22) residuals of pairs (lam (k,), V, W (n, k)) at speed U, without an n x n array
        on the structured path (same definition as :func:`residuals`)."""
        lam = np.atleast_1d(np.asarray(lam))
        if not self.structured:
            pen = assemble(self.prims, U)
            return residuals(pen.E, pen.L, lam, V, W)
        pen = self.pencil
        return residuals_from_products(pen.norm_E, pen.norm_L(U), lam, V, W, pen.E @ V, pen.L_times(U, V),
                                       pen.E.conj().T @ W, pen.Lh_times(U, W))
