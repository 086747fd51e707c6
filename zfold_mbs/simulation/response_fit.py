"""Damped-sinusoid fit of a sampled response (matrix pencil, Hua & Sarkar 1990).

For a uniformly sampled signal ``y_k = sum_j c_j exp(s_j t_k)`` the matrix
pencil method recovers the complex exponents ``s_j = sigma_j + i omega_j``
[1/s] from the shift-invariance of the Hankel matrix of the samples: with
``Y0 = H[:, :-1]``, ``Y1 = H[:, 1:]`` the eigenvalues of ``pinv(Y0_r) Y1_r``
(rank-``order`` truncated by SVD) are ``z_j = exp(s_j dt)``. The amplitudes
follow by least squares on the Vandermonde matrix. Used to read the frequency
and growth rate of simulated free responses (cross-check against the
descriptor eigenvalue, docs/simulation.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zfold_mbs.errors import InputError

__all__ = ["ExponentialFit", "matrix_pencil"]


@dataclass(frozen=True)
class ExponentialFit:
    """Fitted exponents (n,) complex [1/s], amplitudes (n,) (norm over channels), relative residual,
    complex coefficients (n, channels): y(t) = sum_j coefficients[j] exp(s_j (t - t0))."""

    exponents: np.ndarray
    amplitudes: np.ndarray
    residual: float
    coefficients: np.ndarray | None = None
    t0: float = 0.0

    def nearest(self, target: complex | float, significance: float = 0.05) -> complex:
        """Significant exponent (Im > 0) nearest ``target`` in the complex plane [1/s].

        A float target is a frequency [rad/s]. Components whose amplitude is below
        ``significance`` times the largest oscillating amplitude are ignored (a
        high-order fit also returns tiny spurious exponents).
        """
        m = self.exponents.imag > 0
        if not np.any(m):
            raise InputError("fit: no oscillating component found")
        amp = self.amplitudes[m]
        keep = amp >= significance * amp.max()
        cand = self.exponents[m][keep]
        target = complex(0.0, target) if isinstance(target, (int, float)) else complex(target)
        if target.real == 0.0:
            return complex(cand[np.argmin(np.abs(cand.imag - target.imag))])
        return complex(cand[np.argmin(np.abs(cand - target))])

    def dominant(self) -> complex:
        """Oscillating exponent (Im > 0) with the largest amplitude."""
        m = self.exponents.imag > 0
        if not np.any(m):
            raise InputError("fit: no oscillating component found")
        j = np.argmax(np.abs(self.amplitudes[m]))
        return complex(self.exponents[m][j])


def matrix_pencil(t: np.ndarray, y: np.ndarray, order: int) -> ExponentialFit:
    """Fit ``order`` complex exponentials to samples ``y`` at uniform times ``t``.

    Parameters
    ----------
    t : (N,) [s], uniform spacing
    y : (N,) real or complex signal, or (N, m) several channels sharing the exponents
    order : int   number of exponentials (2 per damped sinusoid, plus 1 for an offset)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y)
    if y.ndim == 1:
        y = y[:, None]
    n = t.size
    if n < 4 * order or y.shape[0] != n:
        raise InputError(f"fit: need at least {4 * order} samples for order {order}, got {n}")
    dt = np.diff(t)
    if np.max(np.abs(dt - dt.mean())) > 1e-6 * dt.mean():
        raise InputError("fit: samples must be uniformly spaced")
    h = dt.mean()
    L = n // 2
    H = np.vstack([np.lib.stride_tricks.sliding_window_view(y[:, c], L + 1) for c in range(y.shape[1])])
    U, S, Vh = np.linalg.svd(H, full_matrices=False)
    V = Vh[:order].conj().T
    V0, V1 = V[:-1], V[1:]
    z = np.linalg.eigvals(np.linalg.pinv(V0) @ V1)
    s = np.log(z.astype(complex)) / h
    Z = np.exp(np.outer(t - t[0], s))
    coef, *_ = np.linalg.lstsq(Z, y, rcond=None)
    res = np.linalg.norm(Z @ coef - y) / np.linalg.norm(y)
    amp = np.linalg.norm(coef, axis=1)
    return ExponentialFit(exponents=s, amplitudes=amp, residual=float(res), coefficients=coef, t0=float(t[0]))
