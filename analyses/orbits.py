"""Integration helpers: vector fields, polynomial descriptor systems,
normal-form reconstruction and its error measures (Eq. 47-49, 52, 83).

* :func:`integrate_field` integrates an autonomous field x' = f(x) (real or
  complex state; complex states are integrated as stacked real and
  imaginary parts) with ``scipy.integrate.solve_ivp`` at tight tolerances.
* :class:`DescriptorField` / :func:`integrate_descriptor` integrate
  E x' = L x + F2(x, x) + F3(x, x, x) (Eq. 40) with an LU factorization of
  an invertible E; F2, F3 are symmetric multilinear callables.
* :func:`normal_form_trajectory` integrates z' = N(z) in tau = omega0 t and
  :func:`reconstruct` maps samples through x = K(rho z) (Eq. 47-48, 83).
* :func:`reconstruction_errors` gives e_2 and e_inf of Eq. (49).
* :func:`integrate_variational` integrates x' = f(x) together with
  Xi' = Df(x) Xi, Xi(0) = I (Eq. 52), used by shooting and Floquet.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import lu_factor, lu_solve

from analyses.continuation import fd_jacobian
from analyses.errors import AnalysisInputError

__all__ = [
    "METHODS",
    "Trajectory",
    "to_real",
    "to_complex",
    "real_field",
    "integrate_field",
    "DescriptorField",
    "integrate_descriptor",
    "normal_form_trajectory",
    "reconstruct",
    "ReconstructionErrors",
    "reconstruction_errors",
    "integrate_variational",
]

METHODS = ("DOP853", "Radau", "RK45", "LSODA", "BDF")
# Default tolerances: DOP853 (8th order) reaches ~1e-11 relative over tens of
# periods at rtol 1e-11; Radau needs a Jacobian to stay cheap.
RTOL, ATOL = 1e-11, 1e-13


@dataclass(frozen=True)
class Trajectory:
    """Sampled solution: t (m,) [s or tau], x (m, n) states (complex when the
    initial state was complex), nfev right-hand-side evaluations."""

    t: np.ndarray
    x: np.ndarray
    nfev: int


def to_real(z) -> np.ndarray:
    """Complex (..., n) -> real (..., 2n) as [Re z, Im z]."""
    z = np.asarray(z)
    return np.concatenate([z.real, z.imag], axis=-1)


def to_complex(x) -> np.ndarray:
    """Real (..., 2n) -> complex (..., n), inverse of :func:`to_real`."""
    x = np.asarray(x, dtype=float)
    n = x.shape[-1] // 2
    return x[..., :n] + 1j * x[..., n:]


def real_field(f: Callable) -> Callable:
    """The real field on R^(2n) of a complex field f: C^n -> C^n."""
    return lambda x: to_real(f(to_complex(x)))


def _check_method(method: str) -> None:
    if method not in METHODS:
        raise AnalysisInputError(f"method must be one of {METHODS}, got {method!r}")


def integrate_field(f: Callable, x0, t_span, t_eval=None, *, jac: Callable | None = None,
                    method: str = "DOP853", rtol: float = RTOL,
                    atol: float = ATOL) -> Trajectory:
    """Integrate the autonomous field x' = f(x).

    Parameters
    ----------
    f : callable (n,) -> (n,), real or complex.
    x0 : (n,) initial state; complex -> the field is integrated in real form.
    t_span : (t0, t1); t_eval : (m,) sample times (default: solver steps).
    jac : callable (n,) -> (n, n), real fields only (for implicit methods).
    method, rtol, atol : solve_ivp settings.
    """
    _check_method(method)
    x0 = np.asarray(x0)
    is_complex = np.iscomplexobj(x0)
    if is_complex:
        if jac is not None:
            raise AnalysisInputError("jac is only accepted for real fields")
        rhs, y0 = real_field(f), to_real(x0)
    else:
        rhs, y0 = f, x0.astype(float)
    kwargs = {} if jac is None or method in ("DOP853", "RK45") else {"jac": lambda t, y: jac(y)}
    sol = solve_ivp(lambda t, y: rhs(y), t_span, y0, method=method, t_eval=t_eval,
                    rtol=rtol, atol=atol, **kwargs)
    if not sol.success:
        raise AnalysisInputError(f"integration failed: {sol.message}")
    x = sol.y.T
    return Trajectory(sol.t, to_complex(x) if is_complex else x, int(sol.nfev))


class DescriptorField:
    """x' = E^-1 (L x + F2(x, x) + F3(x, x, x)) for invertible E (Eq. 40).

    Parameters
    ----------
    E, L : (n, n) real arrays.
    F2 : callable (x, y) -> (n,), symmetric bilinear, optional.
    F3 : callable (x, y, z) -> (n,), symmetric trilinear, optional.
    """

    def __init__(self, E, L, F2: Callable | None = None, F3: Callable | None = None):
        E = np.asarray(E, dtype=float)
        L = np.asarray(L, dtype=float)
        n = E.shape[0]
        if E.shape != (n, n) or L.shape != (n, n):
            raise AnalysisInputError(f"E and L must be square and alike, got {E.shape}, {L.shape}")
        if np.linalg.cond(E) > 1e12:
            raise AnalysisInputError(f"E is singular (cond {np.linalg.cond(E):.2e})")
        self.n, self.L, self.F2, self.F3 = n, L, F2, F3
        self._lu = lu_factor(E)

    def __call__(self, x) -> np.ndarray:
        rhs = self.L @ x
        if self.F2 is not None:
            rhs = rhs + self.F2(x, x)
        if self.F3 is not None:
            rhs = rhs + self.F3(x, x, x)
        return lu_solve(self._lu, rhs)

    def jacobian(self, x) -> np.ndarray:
        """E^-1 (L + 2 F2(x, .) + 3 F3(x, x, .)), (n, n), by symmetry of F2, F3."""
        J = self.L.copy()
        eye = np.eye(self.n)
        if self.F2 is not None:
            J += 2.0 * np.column_stack([self.F2(x, e) for e in eye])
        if self.F3 is not None:
            J += 3.0 * np.column_stack([self.F3(x, x, e) for e in eye])
        return lu_solve(self._lu, J)


def integrate_descriptor(E, L, F2, F3, x0, t_span, t_eval=None, *, method: str = "DOP853",
                         rtol: float = RTOL, atol: float = ATOL) -> Trajectory:
    """Integrate E x' = L x + F2(x, x) + F3(x, x, x) from x0 (n,) real.

    Radau and BDF receive the exact Jacobian of :class:`DescriptorField`.
    """
    field_ = DescriptorField(E, L, F2, F3)
    return integrate_field(field_, np.asarray(x0, dtype=float), t_span, t_eval,
                           jac=field_.jacobian, method=method, rtol=rtol, atol=atol)


def normal_form_trajectory(N: Callable, z0, t, omega0: float = 1.0, **kwargs) -> Trajectory:
    """Integrate z' = N(z) with ' = d/dtau, tau = omega0 t (Eq. 42, 47).

    Returns samples at the physical times t (m,) [s] (``Trajectory.t`` is t,
    not tau). kwargs go to :func:`integrate_field`.
    """
    t = np.asarray(t, dtype=float)
    if omega0 <= 0:
        raise AnalysisInputError(f"omega0 must be positive, got {omega0}")
    traj = integrate_field(N, z0, (omega0 * t[0], omega0 * t[-1]), omega0 * t, **kwargs)
    return Trajectory(t, traj.x, traj.nfev)


def reconstruct(K: Callable, z, rho: float = 1.0, C=None, real: bool = False) -> np.ndarray:
    """x = K(rho z) sample by sample, optionally y = C x (Eq. 47-48, 83).

    Parameters
    ----------
    K : callable zeta (k,) -> x (n,), the parameterization of Eq. (41a).
    z : (m, k) or (k,) scaled normal-form samples (Eq. 42: zeta = rho z).
    rho : amplitude scale rho_work.
    C : (p, n) observation operator, optional.
    real : return the real part (K of conjugate-pair coordinates is real up
        to rounding).

    Returns
    -------
    (m, n) states, (m, p) observations with C, or one row for 1-D z (this is
    the mapped initial state of Eq. 48).
    """
    z = np.asarray(z)
    rows = np.atleast_2d(z)
    x = np.array([np.asarray(K(rho * zk)) for zk in rows])
    if C is not None:
        x = x @ np.asarray(C).T
    if real:
        x = x.real
    return x[0] if z.ndim == 1 else x


@dataclass(frozen=True)
class ReconstructionErrors:
    """Eq. (49) per observation: e2_percent (p,) [%], e_inf (p,) [units of y]."""

    e2_percent: np.ndarray
    e_inf: np.ndarray


def reconstruction_errors(y_ref, y_approx) -> ReconstructionErrors:
    """e_2 = 100 ||y_ref - y_approx||_2 / ||y_ref||_2 % and
    e_inf = max_k |y_ref,k - y_approx,k| over samples k (Eq. 49).

    y_ref, y_approx : (m,) or (m, p) samples at the same times (rows);
    each column is one observation.
    """
    a = np.asarray(y_ref, dtype=float)
    b = np.asarray(y_approx, dtype=float)
    if a.shape != b.shape:
        raise AnalysisInputError(f"y_approx has shape {b.shape}, expected {a.shape} like y_ref")
    a2, b2 = a.reshape(a.shape[0], -1), b.reshape(b.shape[0], -1)
    norm = np.linalg.norm(a2, axis=0)
    if np.any(norm == 0):
        raise AnalysisInputError("a reference observation is identically zero; e_2 undefined")
    diff = a2 - b2
    return ReconstructionErrors(100.0 * np.linalg.norm(diff, axis=0) / norm,
                                np.max(np.abs(diff), axis=0))


def integrate_variational(f: Callable, x0, T: float, jac: Callable | None = None, *,
                          method: str = "DOP853", rtol: float = 1e-12,
                          atol: float = 1e-14) -> tuple[np.ndarray, np.ndarray]:
    """Flow and its sensitivity: (x(T), Xi(T)) with Xi' = Df(x) Xi, Xi(0) = I.

    Parameters
    ----------
    f : callable (n,) -> (n,), real autonomous field.
    x0 : (n,) initial state; T : integration time (> 0).
    jac : callable (n,) -> (n, n); central differences of f otherwise.

    Returns
    -------
    x_T : (n,), monodromy-type matrix Xi(T) : (n, n) (Eq. 52 when x0 is on a
    T-periodic orbit).
    """
    _check_method(method)
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    if not T > 0:
        raise AnalysisInputError(f"integration time T must be positive, got {T}")
    Df = jac if jac is not None else (lambda x: fd_jacobian(f, x))

    def rhs(t, y):
        x = y[:n]
        Xi = y[n:].reshape(n, n)
        return np.concatenate([np.asarray(f(x), dtype=float), (Df(x) @ Xi).ravel()])

    y0 = np.concatenate([x0, np.eye(n).ravel()])
    sol = solve_ivp(rhs, (0.0, T), y0, method=method, rtol=rtol, atol=atol)
    if not sol.success:
        raise AnalysisInputError(f"variational integration failed: {sol.message}")
    yT = sol.y[:, -1]
    return yT[:n], yT[n:].reshape(n, n)
