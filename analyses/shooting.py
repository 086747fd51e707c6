"""Newton shooting for periodic orbits of autonomous fields (Eq. 50).

Unknowns (x0, T) solve

    Phi_T(x0) - x0 = 0,     h(x0) = n . (x0 - x_anchor) = 0,

where Phi_T is the flow of x' = f(x). The phase condition h is a
Poincare-type section: the hyperplane through the initial guess x_anchor
orthogonal to the flow there, n = f(x_anchor) / |f(x_anchor)|, held fixed
during the iteration. It removes the time-shift freedom of an autonomous
orbit (Eq. 50) and is transversal as long as the orbit crosses the plane
near the guess. Each Newton step solves the bordered system

    [ M - I    f(Phi_T(x0)) ] [dx]     [Phi_T(x0) - x0]
    [ n^T      0            ] [dT] = - [h(x0)         ]

with M = dPhi_T/dx0 from the variational equations integrated alongside
(Eq. 52); at convergence M is the monodromy matrix of the orbit.
Complex fields (normal forms on C^k) are shot in real form via
:func:`analyses.orbits.real_field`.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from analyses.errors import AnalysisFailure, AnalysisInputError
from analyses.orbits import integrate_variational

__all__ = ["PeriodicOrbit", "shoot_periodic"]


@dataclass(frozen=True)
class PeriodicOrbit:
    """A shooting solution.

    Attributes
    ----------
    x0 : (n,) point on the orbit (on the phase section).
    period : T [units of time of f].
    monodromy : (n, n) dPhi_T/dx0 at the solution (Eq. 52).
    residual : ||Phi_T(x0) - x0||_inf of the last Newton evaluation.
    closure : relative endpoint closure ||Phi_T(x0) - x0||_2 / ||x0||_2 of an
        independent re-integration of the state alone (``closure_method``,
        tolerances ten times tighter), the Table 7 measure.
    iterations : Newton iterations; converged : bool.
    history : residual before each iteration.
    """

    x0: np.ndarray
    period: float
    monodromy: np.ndarray
    residual: float
    closure: float
    iterations: int
    converged: bool
    history: tuple[float, ...]


def shoot_periodic(f: Callable, x0, period0: float, jac: Callable | None = None, *,
                   tol: float = 1e-11, max_iter: int = 25, method: str = "DOP853",
                   rtol: float = 1e-12, atol: float = 1e-14,
                   closure_method: str = "DOP853") -> PeriodicOrbit:
    """Newton shooting with a Poincare phase condition through the guess.

    Parameters
    ----------
    f : callable (n,) -> (n,), real autonomous field.
    x0 : (n,) initial guess on (or near) the orbit; also the section anchor.
    period0 : initial period guess (> 0).
    jac : callable (n,) -> (n, n), optional; central differences otherwise.
    tol : converged when ||Phi_T(x0) - x0||_inf <= tol * max(1, ||x0||_inf)
        and the last correction is below the same bound; the floor of this
        residual is the integration accuracy (rtol, atol).
    max_iter : Newton iteration limit.
    method, rtol, atol : integrator of the state + variational system.
    closure_method : integrator of the independent closure check.
    """
    x = np.asarray(x0, dtype=float).copy()
    n = x.size
    if not period0 > 0:
        raise AnalysisInputError(f"period0 must be positive, got {period0}")
    f_anchor = np.asarray(f(x), dtype=float)
    if f_anchor.shape != (n,) or not np.linalg.norm(f_anchor) > 0:
        raise AnalysisInputError("f(x0) must be a nonzero (n,) vector: x0 is an equilibrium")
    normal = f_anchor / np.linalg.norm(f_anchor)
    anchor = x.copy()
    T = float(period0)
    history = []
    converged = False
    for it in range(1, max_iter + 1):
        xT, M = integrate_variational(f, x, T, jac, method=method, rtol=rtol, atol=atol)
        r = xT - x
        res = float(np.max(np.abs(r)))
        history.append(res)
        bound = tol * max(1.0, float(np.max(np.abs(x))))
        A = np.zeros((n + 1, n + 1))
        A[:n, :n] = M - np.eye(n)
        A[:n, n] = f(xT)
        A[n, :n] = normal
        step = np.linalg.solve(A, -np.r_[r, normal @ (x - anchor)])
        if res <= bound and np.max(np.abs(step)) <= bound:
            converged = True
            break
        x = x + step[:n]
        T = T + step[n]
        if not T > 0:
            raise AnalysisFailure(f"shooting diverged: period became {T}")
    xT2 = solve_ivp(lambda t, y: f(y), (0.0, T), x, method=closure_method,
                    rtol=rtol / 10, atol=atol / 10).y[:, -1]
    closure = float(np.linalg.norm(xT2 - x) / np.linalg.norm(x))
    return PeriodicOrbit(x, T, M, history[-1], closure, it, converged, tuple(history))
