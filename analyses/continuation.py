"""Scaled Newton, pseudo-arclength continuation and unfolding spectra.

* :func:`newton_scaled` solves a square system F(mu) = 0 with the
  column-scaled Newton correction of Eq. (80),
  (J_F D)(D^-1 dmu) = -F, D = diag(box widths) or diag(column norms of J_F),
  e.g. the three double-Hopf conditions F = [beta_L, beta_H, Delta_12]
  (Eq. 38) over (eps_A, phi, V*). Newton is affine invariant in exact
  arithmetic; the scaling matters for the conditioning of the linear
  solve, the step-norm stopping test (measured in box units) and the
  finite-difference steps.
* :func:`continue_curve` traces a solution curve of F: R^(n+1) -> R^n
  (e.g. beta_L = beta_H = 0 over (eps_A, phi, V*), Sec. V A) by
  pseudo-arclength continuation: tangent predictor, Newton corrector on
  the bordered system [F(x); t^T (x - x_pred)] = 0, step growth on quick
  convergence and halving on failure, turning points (sign change of the
  tangent's parameter component) and sign changes of user monitors (e.g.
  the detuning Delta_12 of Eq. 38), each located by Brent's
  bisection/secant method along the curve.
* :func:`unfolding_singular_values` gives the raw and box-scaled singular
  values of an unfolding Jacobian (Eq. 45).

Jacobians come from a user callable or from :func:`fd_jacobian` (central
differences; step rule in its docstring).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from analyses.errors import AnalysisInputError

__all__ = [
    "fd_jacobian",
    "NewtonResult",
    "newton_scaled",
    "UnfoldingSpectrum",
    "unfolding_singular_values",
    "ContinuationSettings",
    "ContinuationEvent",
    "ContinuationResult",
    "continue_curve",
]

Field = Callable[[np.ndarray], np.ndarray]

# Central-difference truncation error ~ h^2 |f'''| and rounding ~ eps |f| / h
# balance at h ~ eps^(1/3), giving ~ eps^(2/3) ~ 4e-11 relative accuracy.
_FD_REL_STEP = np.finfo(float).eps ** (1.0 / 3.0)


def fd_jacobian(F: Field, x, typical=None) -> np.ndarray:
    """Central-difference Jacobian dF/dx, shape (n_out, n_in).

    Step for column j: h_j = eps^(1/3) * max(|x_j|, typical_j) (typical
    defaults to 1; pass the box widths when the unknowns are badly scaled),
    rounded so that x_j + h_j - x_j == h_j exactly.
    """
    x = np.asarray(x, dtype=float)
    typ = np.ones_like(x) if typical is None else np.broadcast_to(
        np.abs(np.asarray(typical, dtype=float)), x.shape)
    cols = []
    for j in range(x.size):
        h = _FD_REL_STEP * max(abs(x[j]), typ[j])
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        cols.append((np.asarray(F(xp)) - np.asarray(F(xm))) / (xp[j] - xm[j]))
    return np.stack(cols, axis=-1)


def _jacobian(F: Field, jac: Field | None, typical) -> Field:
    if jac is not None:
        return lambda x: np.atleast_2d(np.asarray(jac(x), dtype=float))
    return lambda x: np.atleast_2d(fd_jacobian(F, x, typical))


# ---------------------------------------------------------------- Newton (Eq. 80)

@dataclass(frozen=True)
class NewtonResult:
    """Outcome of :func:`newton_scaled`.

    Attributes
    ----------
    x : (n,) solution estimate, physical units.
    residual : ||F(x)||_inf, units of F.
    scaled_step : ||D^-1 dx||_inf of the last correction (box units).
    iterations : Newton iterations taken.
    converged : bool
    history : ||F||_inf before each iteration and at the end.
    """

    x: np.ndarray
    residual: float
    scaled_step: float
    iterations: int
    converged: bool
    history: tuple[float, ...]


def newton_scaled(F: Field, x0, jac: Field | None = None, scale="columns",
                  ftol: float = 1e-12, xtol: float = 1e-13,
                  max_iter: int = 30) -> NewtonResult:
    """Column-scaled Newton for a square system F(x) = 0 (Eq. 80).

    Parameters
    ----------
    F : callable (n,) -> (n,)
    x0 : (n,) initial guess.
    jac : callable (n,) -> (n, n), optional; central differences otherwise.
    scale : "columns" or (n,) array
        D = diag(scale). "columns" uses the Euclidean column norms of J_F at
        each iterate; an array gives fixed box widths (also used as the
        typical sizes of the finite-difference steps).
    ftol : converged when ||F||_inf <= ftol (units of F) ...
    xtol : ... or when the scaled step ||D^-1 dx||_inf <= xtol.
    max_iter : iteration limit.

    A halving backtracking step is taken when a full step increases ||F||.
    """
    x = np.array(x0, dtype=float)
    fixed = None if isinstance(scale, str) else np.asarray(scale, dtype=float)
    if fixed is None and scale != "columns":
        raise AnalysisInputError(f"scale must be 'columns' or an array, got {scale!r}")
    if fixed is not None and (fixed.shape != x.shape or np.any(fixed <= 0)):
        raise AnalysisInputError(f"scale must be {x.shape} positive widths, got {fixed}")
    jacobian = _jacobian(F, jac, fixed)
    f = np.asarray(F(x), dtype=float)
    if f.shape != x.shape:
        raise AnalysisInputError(f"F returns shape {f.shape}; a square system needs {x.shape}")
    history = [float(np.max(np.abs(f)))]
    step = np.inf
    for it in range(1, max_iter + 1):
        if history[-1] <= ftol:
            return NewtonResult(x, history[-1], step, it - 1, True, tuple(history))
        J = jacobian(x)
        d = fixed if fixed is not None else np.linalg.norm(J, axis=0)
        d = np.where(d > 0, d, 1.0)
        y = np.linalg.solve(J * d[None, :], -f)
        step = float(np.max(np.abs(y)))
        lam = 1.0
        for _ in range(12):
            x_try = x + lam * d * y
            f_try = np.asarray(F(x_try), dtype=float)
            if np.max(np.abs(f_try)) <= history[-1] or step * lam <= xtol:
                break
            lam *= 0.5
        x, f = x_try, f_try
        history.append(float(np.max(np.abs(f))))
        if step <= xtol:
            return NewtonResult(x, history[-1], step, it, True, tuple(history))
    ok = history[-1] <= ftol
    return NewtonResult(x, history[-1], step, max_iter, ok, tuple(history))


# ---------------------------------------------------------------- unfolding (Eq. 45)

@dataclass(frozen=True)
class UnfoldingSpectrum:
    """Singular values of an unfolding Jacobian (Eq. 45), descending.

    raw : of J; scaled : of J diag(widths); condition numbers likewise.
    """

    raw: np.ndarray
    scaled: np.ndarray
    condition_raw: float
    condition_scaled: float


def unfolding_singular_values(J, widths) -> UnfoldingSpectrum:
    """Raw and box-scaled singular values of J (m, k); widths (k,) > 0."""
    J = np.atleast_2d(np.asarray(J, dtype=float))
    w = np.asarray(widths, dtype=float)
    if w.shape != (J.shape[1],) or np.any(w <= 0):
        raise AnalysisInputError(f"widths must be {J.shape[1]} positive values, got {w}")
    raw = np.linalg.svd(J, compute_uv=False)
    scaled = np.linalg.svd(J * w[None, :], compute_uv=False)

    def cond(s):
        return float(s[0] / s[-1]) if s[-1] > 0 else np.inf
    return UnfoldingSpectrum(raw, scaled, cond(raw), cond(scaled))


# ---------------------------------------------------------------- continuation

@dataclass(frozen=True)
class ContinuationSettings:
    """Step control of :func:`continue_curve` (lengths in scaled arclength).

    step, min_step, max_step : initial, smallest and largest steps.
    max_steps : accepted-step limit.
    grow, shrink : step factors after a quick corrector / after a failure.
    fast_iterations : corrector iterations counted as quick convergence.
    max_corrector : corrector iteration limit.
    ftol : corrector residual tolerance ||F||_inf (units of F).
    xtol : corrector scaled-step tolerance.
    max_turn : largest accepted angle between consecutive tangents [rad]
        (guards against jumping to another branch).
    locate_tol : arclength tolerance of event location.
    """

    step: float = 0.05
    min_step: float = 1e-8
    max_step: float = 0.2
    max_steps: int = 500
    grow: float = 1.5
    shrink: float = 0.5
    fast_iterations: int = 3
    max_corrector: int = 8
    ftol: float = 1e-12
    xtol: float = 1e-13
    max_turn: float = 0.5
    locate_tol: float = 1e-13

    def __post_init__(self) -> None:
        if not 0 < self.min_step <= self.step <= self.max_step:
            raise AnalysisInputError(
                f"need 0 < min_step <= step <= max_step, got {self.min_step}, {self.step}, "
                f"{self.max_step}")
        if not (self.grow >= 1.0 and 0 < self.shrink < 1.0):
            raise AnalysisInputError(f"need grow >= 1 and 0 < shrink < 1, got {self.grow}, "
                                     f"{self.shrink}")


@dataclass(frozen=True)
class ContinuationEvent:
    """A located turning point or monitor zero.

    kind : "turning" or "monitor"; name : monitor name ("turning" for turning
    points); segment : index i of the accepted point before the event (the
    event lies between points i and i + 1); x : (n+1,) located point;
    tangent : (n+1,) unit tangent in physical coordinates; arclength :
    scaled arclength from the start; value : monitor value at x (turning:
    the tangent's parameter component); residual : ||F(x)||_inf.
    """

    kind: str
    name: str
    segment: int
    x: np.ndarray
    tangent: np.ndarray
    arclength: float
    value: float
    residual: float


@dataclass(frozen=True)
class ContinuationResult:
    """A traced curve.

    points : (m, n+1) accepted points; tangents : (m, n+1) unit tangents in
    physical coordinates; arclength : (m,) scaled arclength; residuals :
    (m,) ||F||_inf; monitors : name -> (m,) values; events : located events
    in order; status : why the run stopped ("max_steps", "bounds", "closed"
    when the curve returns to its start, "min_step" when halving fails);
    steps_rejected : predictor-corrector attempts rejected and retried.
    """

    points: np.ndarray
    tangents: np.ndarray
    arclength: np.ndarray
    residuals: np.ndarray
    monitors: dict[str, np.ndarray]
    events: tuple[ContinuationEvent, ...]
    status: str
    steps_rejected: int = field(default=0)

    def events_of(self, kind: str) -> list[ContinuationEvent]:
        return [e for e in self.events if e.kind == kind]


class _Curve:
    """F, J and tangents in scaled coordinates y = x / scale."""

    def __init__(self, F, jac, scale, settings):
        self.F, self.scale, self.s = F, scale, settings
        self.J = _jacobian(F, jac, scale)

    def f(self, y):
        return np.asarray(self.F(y * self.scale), dtype=float)

    def jac(self, y):
        return self.J(y * self.scale) * self.scale[None, :]

    def tangent(self, y, border):
        J = self.jac(y)
        t = np.linalg.solve(np.vstack([J, border]), np.r_[np.zeros(J.shape[0]), 1.0])
        return t / np.linalg.norm(t)

    def correct(self, y_pred, t):
        """Newton on [F(y); t.(y - y_pred)] = 0; returns (y, iterations) or None."""
        y = y_pred.copy()
        f = self.f(y)
        for it in range(1, self.s.max_corrector + 1):
            rhs = -np.r_[f, t @ (y - y_pred)]
            try:
                dy = np.linalg.solve(np.vstack([self.jac(y), t]), rhs)
            except np.linalg.LinAlgError:
                return None
            y = y + dy
            if not np.all(np.isfinite(y)):
                return None
            f = self.f(y)
            if np.max(np.abs(f)) <= self.s.ftol or np.max(np.abs(dy)) <= self.s.xtol:
                return y, it
        return None


def continue_curve(F: Field, x0, jac: Field | None = None, *, direction=None,
                   scale=None, monitors: Mapping[str, Callable] | None = None,
                   param_index: int = -1, bounds=None,
                   settings: ContinuationSettings = ContinuationSettings()
                   ) -> ContinuationResult:
    """Pseudo-arclength continuation of F(x) = 0, F: R^(n+1) -> R^n.

    Parameters
    ----------
    F : callable (n+1,) -> (n,)
    x0 : (n+1,) point near the curve; it is first projected onto the curve
        orthogonally to the tangent.
    jac : callable (n+1,) -> (n, n+1), optional; central differences otherwise.
    direction : (n+1,) vector, optional; the curve is traced in the direction
        with positive projection on it (default: increasing parameter
        component ``x[param_index]``).
    scale : (n+1,) positive widths, optional; continuation runs in
        y = x / scale, so step lengths are measured in box units.
    monitors : name -> callable (n+1,) -> float; sign changes are located.
    param_index : component whose tangent sign change marks a turning point.
    bounds : ((n+1,), (n+1,)) lower and upper limits; stop on leaving them.
    settings : ContinuationSettings
    """
    st = settings
    x0 = np.asarray(x0, dtype=float)
    scale = np.ones_like(x0) if scale is None else np.asarray(scale, dtype=float)
    if scale.shape != x0.shape or np.any(scale <= 0):
        raise AnalysisInputError(f"scale must be {x0.shape} positive widths, got {scale}")
    curve = _Curve(F, jac, scale, st)
    f0 = curve.f(x0 / scale)
    if f0.shape != (x0.size - 1,):
        raise AnalysisInputError(
            f"F returns shape {f0.shape}; a curve in R^{x0.size} needs {x0.size - 1} equations")
    monitors = dict(monitors or {})
    if "turning" in monitors:
        raise AnalysisInputError("monitor name 'turning' is reserved for turning points")
    p = param_index % x0.size
    lo, hi = (None, None) if bounds is None else (np.asarray(bounds[0]), np.asarray(bounds[1]))

    y = x0 / scale
    _, _, vt = np.linalg.svd(curve.jac(y))
    t = vt[-1]
    ref = np.eye(x0.size)[p] if direction is None else np.asarray(direction, float) / scale
    if t @ ref < 0:
        t = -t
    got = curve.correct(y, t)
    if got is None:
        raise AnalysisInputError("corrector failed to reach the curve from x0")
    y = got[0]
    t = curve.tangent(y, t)

    def mon_values(y_, t_):
        x_ = y_ * scale
        vals = {name: float(g(x_)) for name, g in monitors.items()}
        vals["turning"] = float(t_[p])
        return vals

    ys, ts, arcs = [y], [t], [0.0]
    vals = [mon_values(y, t)]
    events: list[ContinuationEvent] = []
    ds, rejected, status = st.step, 0, "max_steps"
    while len(ys) <= st.max_steps:
        got = curve.correct(ys[-1] + ds * ts[-1], ts[-1])
        t_new = None
        if got is not None:
            try:
                t_new = curve.tangent(got[0], ts[-1])
            except np.linalg.LinAlgError:
                t_new = None
        if t_new is None or t_new @ ts[-1] < np.cos(st.max_turn):
            rejected += 1
            ds *= st.shrink
            if ds < st.min_step:
                status = "min_step"
                break
            continue
        y_new, its = got
        arc = arcs[-1] + float(np.linalg.norm(y_new - ys[-1]))
        v_new = mon_values(y_new, t_new)
        i = len(ys) - 1
        for name in v_new:
            if vals[-1][name] * v_new[name] < 0:
                events.append(_locate(curve, monitors, name, p, i, ys[-1], ts[-1],
                                      y_new, arcs[-1], scale))
        ys.append(y_new)
        ts.append(t_new)
        arcs.append(arc)
        vals.append(v_new)
        x_new = y_new * scale
        if lo is not None and (np.any(x_new < lo) or np.any(x_new > hi)):
            status = "bounds"
            break
        if len(ys) > 3 and np.linalg.norm(y_new - ys[0]) < ds and t_new @ ts[0] > 0:
            status = "closed"
            break
        if its <= st.fast_iterations:
            ds = min(ds * st.grow, st.max_step)

    pts = np.array(ys) * scale
    tans = np.array(ts) * scale
    tans /= np.linalg.norm(tans, axis=1, keepdims=True)
    res = np.array([np.max(np.abs(curve.f(y_))) for y_ in ys])
    mons = {name: np.array([v[name] for v in vals]) for name in monitors}
    events.sort(key=lambda e: e.arclength)
    return ContinuationResult(pts, tans, np.array(arcs), res, mons, tuple(events), status,
                              rejected)


def _locate(curve, monitors, name, p, segment, ya, ta, yb, arc_a, scale):
    """Brent's method on s in [0, t_a.(y_b - y_a)] along the curve point y(s)."""
    cache: dict[float, np.ndarray] = {}

    def point(s):
        if s not in cache:
            got = curve.correct(ya + s * ta, ta)
            if got is None:
                raise AnalysisInputError(f"corrector failed while locating {name!r}")
            cache[s] = got[0]
        return cache[s]

    def g(s):
        y_ = point(s)
        if name == "turning":
            return curve.tangent(y_, ta)[p]
        return float(monitors[name](y_ * scale))

    s_b = float(ta @ (yb - ya))
    s = brentq(g, 0.0, s_b, xtol=curve.s.locate_tol, rtol=4 * np.finfo(float).eps)
    y_ = point(s)
    t_ = curve.tangent(y_, ta) * scale
    arc = arc_a + float(np.linalg.norm(y_ - ya))
    return ContinuationEvent("turning" if name == "turning" else "monitor", name, segment,
                             y_ * scale, t_ / np.linalg.norm(t_), arc, float(g(s)),
                             float(np.max(np.abs(curve.f(y_)))))
