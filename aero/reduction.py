"""Balanced wake reduction, total FRF error and common wake coordinates.

Implements paper Eq. (26), (29), (35) and (78) on the speed-free wake blocks
of Eq. (19) and (75),

    G_a(s) = U C1 (sI - U A1)^-1 U B1 + U D1 + s Ddot1,

input = control-point normal velocities [m/s] (m ports), output = panel
normal forces [N] (p ports; a caller may fold in air density and areas).

* :func:`balanced_truncation` (:func:`reduce_wake` for an
  ``aero.linear.LinearUVLM``) -- square-root balanced truncation of the
  strictly proper part only (Eq. 26): Petrov-Galerkin bases ``V, W``
  (n x r) with ``W^T V = I_r`` and ``A1r = W^T A1 V, B1r = W^T B1,
  C1r = C1 V`` (Eq. 35). ``D1`` and ``Ddot1`` are never projected.
* Speed independence. For ``(U A1, U B1, U C1)`` both gramians are ``U``
  times those of ``(A1, B1, C1)`` (substitute into the Lyapunov equations),
  so the Hankel singular values scale by ``U`` while the balancing
  transformation, hence ``V, W`` and the speed-free reduced blocks, does
  not depend on ``U``. One reduction per geometry serves every speed.
* :func:`frequency_grid` and :func:`frf_error` -- the total transfer error
  of Eq. (29) on a reduced-frequency grid ``k = omega b / U``, the same
  direct and pressure-rate terms in reference and reduced model, with
  optional port matrices (generalized transfer ``P_out G_a P_in``).
* :func:`common_basis` -- fixed wake coordinates from weighted collections
  of per-sample balanced bases (Eq. 78), factored biorthogonally
  (square-root style) so that ``W_w^T V_w = I``.

All matrices are real; ``W^H = W^T``.

Measured on the baseline Z-fold surface at fold 30 deg (Table 2 grid, 576
wake states, 144 panels; k = 0.01..2, 60 points, trapezoidal in ln k;
aero.linear with the shed row dx/4 behind the trailing edge), Eq. (29) total error with panel ports for
r_w = 1..10: 7.24 5.47 4.33 3.60 3.14 2.84 2.62 2.45 2.31 2.19 %. Balanced
on, and measured with, per-component heave/pitch ports: 19.98 11.02 2.08
1.11 0.52 0.08 0.08 0.05 % for r_w = 1..8 (paper, r_w = 4 with its
structural ports: 0.24-0.39 %). On a reduced-frequency grid Eq. (29) does
not depend on U (``G/U`` is a function of k only, Eq. 19).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
import scipy.linalg as sla

from aero.errors import AeroInputError
from aero.gramians import (
    GramianFactor,
    Method,
    SparsePlusLowRank,
    as_operator,
    gramian_factor,
    shifted_solver,
    transpose_of,
)

__all__ = [
    "BalancedWake",
    "project_wake",
    "balanced_truncation",
    "balance_factors",
    "reduce_wake",
    "FrequencyGrid",
    "frequency_grid",
    "transfer",
    "frf_error",
    "CommonWakeBasis",
    "common_basis",
]


def _matrix(x, name: str, rows: int | None = None, cols: int | None = None) -> np.ndarray:
    arr = np.array(x, dtype=float, copy=True)
    if arr.ndim != 2:
        raise AeroInputError(f"{name} must be a 2-D array, got shape {arr.shape}")
    if (rows is not None and arr.shape[0] != rows) or (cols is not None and arr.shape[1] != cols):
        raise AeroInputError(f"{name} must have shape ({rows}, {cols}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise AeroInputError(f"{name} contains non-finite entries")
    return arr


def _sign_gauge(v: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flip each pair ``(v_i, w_i)`` so that the largest-magnitude entry of ``v_i``
    is positive (fixes the sign freedom of a balanced basis; ``W^T V`` unchanged)."""
    idx = np.argmax(np.abs(v), axis=0)
    s = np.sign(v[idx, np.arange(v.shape[1])])
    s[s == 0] = 1.0
    return v * s, w * s


@dataclass(frozen=True)
class BalancedWake:
    """Balanced truncation of the speed-free strictly proper wake system.

    Attributes
    ----------
    V, W : ndarray, shape (n, r)
        Right and left Petrov-Galerkin bases, ``W^T V = I_r``; ``Gamma_w ~ V z_w``
        (Eq. 26), ``z_w = W^T Gamma_w``. Speed independent.
    hsv : ndarray, shape (n_hsv,)
        Hankel singular values of ``(A1, B1, C1)`` (of ``(A1, B1 P_in, P_out C1)``
        when balanced with ports) in decreasing order (all that
        the gramian factors resolve, not only the retained ``r``); those of the
        physical system at speed ``U`` are ``U * hsv``.
    a1r : ndarray (r, r) [1/m]; b1r : ndarray (r, m); c1r : ndarray (p, r)
        Reduced speed-free blocks ``W^T A1 V``, ``W^T B1``, ``C1 V`` (Eq. 35).
    controllability, observability : GramianFactor
        The factors used (rank, method, residual) for diagnostics.
    """

    V: np.ndarray
    W: np.ndarray
    hsv: np.ndarray
    a1r: np.ndarray
    b1r: np.ndarray
    c1r: np.ndarray
    controllability: GramianFactor
    observability: GramianFactor

    @property
    def order(self) -> int:
        return self.V.shape[1]

    @property
    def retained_hsv(self) -> np.ndarray:
        """``hsv[:r]``, the weights ``Sigma_a`` of Eq. (78)."""
        return self.hsv[: self.order]

    def error_bound(self) -> float:
        """Glover's H-infinity bound ``2 * sum(hsv[r:])`` for the strictly proper
        part of the speed-free system that was balanced (with its ports, if any;
        multiply by ``U`` for the physical system). Hankel singular values below
        the gramian resolution (``rank_tol``) are not included."""
        return float(2.0 * self.hsv[self.order:].sum())


def project_wake(a1, b1: np.ndarray, c1: np.ndarray, V: np.ndarray, W: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Petrov-Galerkin projection of Eq. (35): ``(W^T A1 V, W^T B1, C1 V)``.

    Parameters
    ----------
    a1 : ndarray (n, n) or SparsePlusLowRank
    b1 : ndarray (n, m); c1 : ndarray (p, n)
    V, W : ndarray (n, r)
    """
    a1 = as_operator(a1)
    n = a1.shape[0]
    V = _matrix(V, "V", rows=n)
    W = _matrix(W, "W", rows=n, cols=V.shape[1])
    b1 = _matrix(b1, "B1", rows=n)
    c1 = _matrix(c1, "C1", cols=n)
    return W.T @ (a1 @ V), W.T @ b1, c1 @ V


def balanced_truncation(
    a1,
    b1,
    c1,
    order: int,
    *,
    p_in: np.ndarray | None = None,
    p_out: np.ndarray | None = None,
    method: Method = "auto",
    tol: float = 1e-10,
    rank_tol: float = 1e-8,
) -> BalancedWake:
    """Square-root balanced truncation of the strictly proper wake part (Eq. 26).

    With ``P ~ Zc Zc^T``, ``Q ~ Zo Zo^T`` and ``Zo^T Zc = U S Y^T``:
    ``V = Zc Y_r S_r^-1/2``, ``W = Zo U_r S_r^-1/2``, so ``W^T V = I_r`` and
    the reduced gramians are both ``diag(S_r)``.

    Ports. With ``p_in``/``p_out`` the gramians are those of the generalized
    transfer ``(A1, B1 P_in, P_out C1)`` (e.g. structural normal-flow input
    ``N_v`` and virtual-work output of Eq. 16), so the balancing ranks wake
    directions by their effect on the generalized force; the reduced blocks
    are still ``W^T B1`` and ``C1 V`` on all panels (Eq. 35). On the Z-fold
    baseline with per-component heave/pitch ports this lowers the ported
    Eq. (29) error at ``r_w = 6`` from 1.47 % (panel-balanced) to 0.08 %
    (module docstring); the paper's small errors at ``r_w = 4`` suggest it
    balances the generalized transfer too.

    Parameters
    ----------
    a1 : ndarray (n, n) or SparsePlusLowRank
        Speed-free wake generator [1/m], stable.
    b1 : ndarray, shape (n, m)
        Speed-free input block (control-point normal velocity -> wake).
    c1 : ndarray, shape (p, n)
        Speed-free output block (wake -> panel force).
    order : int
        Retained wake order ``r_w``, ``1 <= r_w <=`` number of resolved HSVs.
    p_in : ndarray (m, n_in), optional
        Input port matrix used for the gramians only.
    p_out : ndarray (n_out, p), optional
        Output port matrix used for the gramians only.
    method, tol, rank_tol
        Gramian solver options, see :func:`aero.gramians.gramian_factor`.

    Returns
    -------
    BalancedWake
    """
    a1 = as_operator(a1)
    n = a1.shape[0]
    b1 = _matrix(b1, "B1", rows=n)
    c1 = _matrix(c1, "C1", cols=n)
    if not isinstance(order, (int, np.integer)) or order < 1:
        raise AeroInputError(f"order must be a positive integer, got {order!r}")
    b_gram = b1 if p_in is None else b1 @ _matrix(p_in, "P_in", rows=b1.shape[1])
    c_gram = c1 if p_out is None else _matrix(p_out, "P_out", cols=c1.shape[0]) @ c1
    zc = gramian_factor(a1, b_gram, method=method, tol=tol, rank_tol=rank_tol)
    zo = gramian_factor(transpose_of(a1), c_gram.T, method=method, tol=tol, rank_tol=rank_tol)
    return balance_factors(a1, b1, c1, zc, zo, order)


def balance_factors(a1, b1: np.ndarray, c1: np.ndarray, zc: GramianFactor, zo: GramianFactor,
                    order: int) -> BalancedWake:
    """Square-root balancing step of :func:`balanced_truncation` on given factors.

    Parameters
    ----------
    a1, b1, c1
        As in :func:`balanced_truncation`.
    zc, zo : GramianFactor
        Controllability factor of ``(A1, B1)`` and observability factor of
        ``(A1^T, C1^T)``, e.g. from :func:`aero.gramians.gramian_factor`.
    order : int
        Retained order.
    """
    a1 = as_operator(a1)
    n = a1.shape[0]
    b1 = _matrix(b1, "B1", rows=n)
    c1 = _matrix(c1, "C1", cols=n)
    if zc.factor.shape[0] != n or zo.factor.shape[0] != n:
        raise AeroInputError(f"gramian factors must have {n} rows, got {zc.factor.shape[0]} and {zo.factor.shape[0]}")
    if not isinstance(order, (int, np.integer)) or order < 1:
        raise AeroInputError(f"order must be a positive integer, got {order!r}")
    u, s, yt = sla.svd(zo.factor.T @ zc.factor, full_matrices=False)
    resolved = int(np.count_nonzero(s > np.finfo(float).eps * s[0])) if s.size and s[0] > 0 else 0
    if order > resolved:
        raise AeroInputError(f"order={order} exceeds the {resolved} resolved Hankel singular values")
    s = s[:resolved]
    scale = 1.0 / np.sqrt(s[:order])
    V = zc.factor @ (yt[:order].T * scale)
    W = zo.factor @ (u[:, :order] * scale)
    V, W = _sign_gauge(V, W)
    a1r, b1r, c1r = project_wake(a1, b1, c1, V, W)
    return BalancedWake(V, W, s, a1r, b1r, c1r, zc, zo)


def reduce_wake(model, order: int, **options) -> BalancedWake:
    """Balanced truncation of a linear UVLM (``aero.linear.LinearUVLM``) in structured form.

    Uses ``model.wake_generator_factors()`` (``A1 = S1 + L R``), ``model.B1`` and
    ``model.C1``; ``options`` go to :func:`balanced_truncation`. ``D1`` and
    ``Ddot1`` stay with the model in natural coordinates.
    """
    for attr in ("wake_generator_factors", "B1", "C1"):
        if not hasattr(model, attr):
            raise AeroInputError(f"model has no {attr!r}: expected an aero.linear.LinearUVLM")
    a1 = SparsePlusLowRank(*model.wake_generator_factors())
    return balanced_truncation(a1, model.B1, model.C1, order, **options)


@dataclass(frozen=True)
class FrequencyGrid:
    """Frequency grid and weights for Eq. (29).

    Attributes
    ----------
    k : ndarray (n_f,)
        Reduced frequencies ``k = omega b / U`` [-], log spaced.
    omega : ndarray (n_f,)
        Circular frequencies [rad/s].
    weights : ndarray (n_f,)
        ``w_k`` of Eq. (29): trapezoidal weights in ``ln k`` (default), so the
        sum approximates ``int ||.||_F^2 d(ln k)``, or all ones (uniform).
    speed : float
        ``U`` [m/s] the grid was made for.
    """

    k: np.ndarray
    omega: np.ndarray
    weights: np.ndarray
    speed: float


def frequency_grid(
    semichord: float,
    speed: float,
    *,
    k_min: float = 0.01,
    k_max: float = 2.0,
    count: int = 60,
    weighting: Literal["trapezoidal", "uniform"] = "trapezoidal",
) -> FrequencyGrid:
    """Log-spaced reduced-frequency grid ``k_min .. k_max`` (Eq. 29).

    Parameters
    ----------
    semichord : float
        Reference semichord ``b`` [m] (0.09 m for the Z-fold card).
    speed : float
        Freestream speed ``U`` [m/s].
    k_min, k_max : float
        Reduced-frequency range, ``0 < k_min < k_max``.
    count : int
        Number of frequencies (>= 2).
    weighting : {"trapezoidal", "uniform"}
        Trapezoidal in ``ln k`` or uniform weights.
    """
    if not (semichord > 0 and np.isfinite(semichord)):
        raise AeroInputError(f"semichord must be positive, got {semichord}")
    if not (speed > 0 and np.isfinite(speed)):
        raise AeroInputError(f"speed must be positive, got {speed}")
    if not (0 < k_min < k_max and np.isfinite(k_max)):
        raise AeroInputError(f"need 0 < k_min < k_max, got k_min={k_min}, k_max={k_max}")
    if count < 2:
        raise AeroInputError(f"count must be >= 2, got {count}")
    k = np.geomspace(k_min, k_max, count)
    if weighting == "trapezoidal":
        h = np.log(k_max / k_min) / (count - 1)
        w = np.full(count, h)
        w[[0, -1]] = 0.5 * h
    elif weighting == "uniform":
        w = np.ones(count)
    else:
        raise AeroInputError(f"weighting must be 'trapezoidal' or 'uniform', got {weighting!r}")
    return FrequencyGrid(k, k * speed / semichord, w, float(speed))


def transfer(
    a1,
    b1: np.ndarray,
    c1: np.ndarray,
    d1: np.ndarray,
    ddot1: np.ndarray,
    speed: float,
    omega: np.ndarray,
    *,
    p_in: np.ndarray | None = None,
    p_out: np.ndarray | None = None,
) -> np.ndarray:
    """Frequency response of Eq. (75) with the speed factors of Eq. (19).

    ``G(i w) = P_out [U C1 (i w I - U A1)^-1 U B1 + U D1 + i w Ddot1] P_in``,
    evaluated as ``U C1 (i w/U I - A1)^-1 B1`` (one shifted structured solve per
    frequency for a :class:`SparsePlusLowRank` generator).

    Parameters
    ----------
    a1 : ndarray (n, n) or SparsePlusLowRank
        Full or reduced speed-free generator [1/m].
    b1 : (n, m); c1 : (p, n); d1 : (p, m); ddot1 : (p, m)
        Speed-free blocks (``Ddot1`` in output units times s/m).
    speed : float
        ``U`` [m/s].
    omega : ndarray (n_f,)
        Circular frequencies [rad/s].
    p_in : ndarray (m, n_in), optional
        Input port matrix (e.g. the normal-flow map ``N_v`` or ``N_q1``).
    p_out : ndarray (n_out, p), optional
        Output port matrix (e.g. the virtual-work pullback of Eq. 16).

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)
    """
    a1 = as_operator(a1)
    n = a1.shape[0]
    b1 = _matrix(b1, "B1", rows=n)
    c1 = _matrix(c1, "C1", cols=n)
    m, p = b1.shape[1], c1.shape[0]
    d1 = _matrix(d1, "D1", rows=p, cols=m)
    ddot1 = _matrix(ddot1, "Ddot1", rows=p, cols=m)
    p_in = np.eye(m) if p_in is None else _matrix(p_in, "P_in", rows=m)
    p_out = np.eye(p) if p_out is None else _matrix(p_out, "P_out", cols=p)
    if not (speed > 0 and np.isfinite(speed)):
        raise AeroInputError(f"speed must be positive, got {speed}")
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    b_in, c_out = b1 @ p_in, p_out @ c1
    d_out, dd_out = p_out @ d1 @ p_in, p_out @ ddot1 @ p_in
    g = np.empty((omega.size, c_out.shape[0], b_in.shape[1]), dtype=complex)
    for i, w in enumerate(omega):
        s = 1j * w / speed
        # shifted_solver solves (A1 + q I) x = b; here q = -s gives (A1 - s I)^-1
        x = -shifted_solver(a1, -s)(b_in.astype(complex))
        g[i] = speed * (c_out @ x) + speed * d_out + 1j * w * dd_out
    return g


def frf_error(reference: np.ndarray, approximation: np.ndarray, weights: np.ndarray) -> float:
    """Total transfer error of Eq. (29) in percent.

    ``e_G = 100 sqrt( sum_k w_k ||G_r - G_ref||_F^2 / sum_k w_k ||G_ref||_F^2 )``.

    Parameters
    ----------
    reference, approximation : ndarray, complex, shape (n_f, n_out, n_in)
        From :func:`transfer` with the same grid, ports, ``D1`` and ``Ddot1``.
    weights : ndarray (n_f,)
        ``FrequencyGrid.weights``.
    """
    ref = np.asarray(reference)
    app = np.asarray(approximation)
    w = np.asarray(weights, dtype=float)
    if ref.shape != app.shape or ref.ndim != 3 or w.shape != (ref.shape[0],):
        raise AeroInputError(f"shapes differ: reference {ref.shape}, approximation {app.shape}, weights {w.shape}")
    num = np.sum(w * np.sum(np.abs(app - ref) ** 2, axis=(1, 2)))
    den = np.sum(w * np.sum(np.abs(ref) ** 2, axis=(1, 2)))
    if den == 0:
        raise AeroInputError("reference transfer is zero on the grid")
    return float(100.0 * np.sqrt(num / den))


@dataclass(frozen=True)
class CommonWakeBasis:
    """Fixed wake coordinates shared by several parameter samples (Eq. 35, 78).

    Attributes
    ----------
    V, W : ndarray, shape (n, r)
        ``W^T V = I_r``; project each sample's ``A1, B1, C1`` with
        :func:`project_wake`.
    singular_values : ndarray
        Singular values of ``W_coll^T V_coll`` (all of them); the retained ones
        play the role of the Hankel singular values of the pooled samples.
    """

    V: np.ndarray
    W: np.ndarray
    singular_values: np.ndarray

    @property
    def order(self) -> int:
        return self.V.shape[1]


def common_basis(
    samples: Sequence[BalancedWake] | Sequence[tuple[np.ndarray, np.ndarray, np.ndarray]],
    order: int,
) -> CommonWakeBasis:
    """Common Petrov-Galerkin wake basis from several samples (Eq. 78).

    Forms ``V_coll = [V_1 S_1^1/2, ..., V_m S_m^1/2]`` and
    ``W_coll = [W_1 S_1^1/2, ...]`` and factors ``W_coll^T V_coll = U S Y^T``;
    then ``V_w = V_coll Y_r S_r^-1/2``, ``W_w = W_coll U_r S_r^-1/2``, so
    ``W_w^T V_w = I_r``. For identical samples this returns the single-sample
    balanced basis (up to the sign gauge): the collection is a repeated copy.
    Samples of one geometry at different speeds give the same basis (their
    ``V, W`` coincide and the weights differ by a common factor ``U``).

    Choose ``order`` no larger than the per-sample orders ``r_a``: beyond
    them the pooled collection holds only the small differences between
    samples, the retained singular values drop sharply and the oblique
    projection degrades (measured on the test systems: the Eq. 29 error at
    ``r = 12`` from ``r_a = 8`` samples was 5x that of ``r = 8``). Larger
    ``r_a`` than ``order`` change little, because of the ``S_a^1/2`` weights.
    On the Z-fold baseline (fold 27.5 / 30 / 32.5 deg, ``r_a = 8``) the common
    basis gives Eq. (29) errors within 0.05 % (relative) of each sample's own
    balanced truncation for ``r = 4 .. 8`` (0.3 % with the earlier shed-row placement).

    Parameters
    ----------
    samples : sequence of BalancedWake, or of (V_a, W_a, hsv_a)
        Per-sample bases (n x r_a) and their retained Hankel singular values
        (r_a,). The samples must share the wake dimension n (same wake grid).
    order : int
        Common order ``r``, ``1 <= r <= sum r_a``.
    """
    if len(samples) == 0:
        raise AeroInputError("common_basis needs at least one sample")
    vs, ws = [], []
    n = None
    for a, smp in enumerate(samples):
        if isinstance(smp, BalancedWake):
            v, w, sig = smp.V, smp.W, smp.retained_hsv
        else:
            v, w, sig = smp
        v = _matrix(v, f"V[{a}]", rows=n)
        n = v.shape[0]
        w = _matrix(w, f"W[{a}]", rows=n, cols=v.shape[1])
        sig = np.asarray(sig, dtype=float)
        if sig.shape != (v.shape[1],) or np.any(sig <= 0):
            raise AeroInputError(f"hsv[{a}] must be {v.shape[1]} positive values, got shape {sig.shape}")
        vs.append(v * np.sqrt(sig))
        ws.append(w * np.sqrt(sig))
    v_coll, w_coll = np.hstack(vs), np.hstack(ws)
    if not isinstance(order, (int, np.integer)) or not 1 <= order <= v_coll.shape[1]:
        raise AeroInputError(f"order must be an integer in [1, {v_coll.shape[1]}], got {order!r}")
    u, s, yt = sla.svd(w_coll.T @ v_coll)
    if s[order - 1] <= 1e-14 * s[0]:
        raise AeroInputError(f"order={order} exceeds the numerical rank of the pooled collection")
    scale = 1.0 / np.sqrt(s[:order])
    V = v_coll @ (yt[:order].T * scale)
    W = w_coll @ (u[:, :order] * scale)
    V, W = _sign_gauge(V, W)
    return CommonWakeBasis(V, W, s)
