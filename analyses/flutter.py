"""Neutral speeds, flutter envelope, L/H labels, V-g/V-f and root-locus data (Eq. 30-32).

A branch-specific neutral speed V_j0 solves Re lam_j(V) = 0 (Eq. 30-31). It
is bracketed on the tracked sweep and refined by safeguarded Newton
iteration with the analytic d lam/dU of Eq. (37); the eigenpair at every
trial speed is re-found by continuation (:func:`analyses.tracking.march`)
from the nearer bracket end, so the root finder never switches branch. The
flutter envelope is the minimum neutral speed (Eq. 31); the branch that
attains it is the controlling branch. V-g and V-f data follow Eq. (32):
g_j = Re lam_j / |Im lam_j|, f_j = |Im lam_j| (divided by omega_0 if given).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.linalg as sla

from analyses.descriptor import Primitives
from analyses.eigen import TargetedSolver
from analyses.errors import AnalysisInputError
from analyses.structured import StructuredGenerator
from analyses.tracking import TrackedBranches, Stepper, march, track_branches

__all__ = [
    "NeutralPoint",
    "FlutterResult",
    "refine_neutral",
    "neutral_points",
    "label_low_high",
    "flutter_analysis",
    "divergence_speeds",
    "VgVf",
    "vg_vf",
    "root_locus",
]


@dataclass(frozen=True, eq=False)
class NeutralPoint:
    """A neutral crossing Re lam_j = 0 of branch j.

    speed [m/s], frequency = Im lam [rad/s], eigenvalue, right/left pair (Eq. 22),
    dlam_dU [1/s per m/s], direction +1 (stable -> unstable) or -1 (restabilizing),
    kind 'flutter' (oscillatory root, |Im lam| > freq_tol) or 'divergence' (a
    real root through lam = 0, after the pair coalesced on the real axis).
    """

    branch: int
    speed: float
    frequency: float
    eigenvalue: complex
    right: np.ndarray
    left: np.ndarray
    dlam_dU: complex
    direction: int
    kind: str = "flutter"


@dataclass(frozen=True, eq=False)
class FlutterResult:
    """Tracked branches with their neutral crossings and the flutter envelope (Eq. 31).

    neutral maps branch -> first destabilizing flutter crossing; flutter_speed [m/s]
    and flutter_frequency [rad/s] are None when no branch crosses in the sweep.
    divergence_speed [m/s] is the lowest static divergence speed in the sweep range
    (:func:`divergence_speeds`), None if there is none; it never sets the flutter
    envelope. labels maps 'L'/'H' -> branch index (see :func:`label_low_high`).
    """

    tracked: TrackedBranches
    crossings: tuple
    neutral: Mapping[int, NeutralPoint]
    flutter_speed: float | None
    flutter_frequency: float | None
    controlling_branch: int | None
    labels: Mapping[str, int] = field(default_factory=dict)
    divergence_speed: float | None = None


def _bracket_indices(tracked: TrackedBranches, j: int) -> list[tuple[int, int]]:
    g = tracked.eigenvalues[j].real
    out = []
    for k in range(g.size - 1):
        if g[k] == 0.0:
            continue
        if g[k] * g[k + 1] < 0 or g[k + 1] == 0.0:
            out.append((k, 1 if g[k] < 0 else -1))
    return out


def refine_neutral(prims: Primitives, tracked: TrackedBranches, j: int, k: int, *,
                   stepper: Stepper | None = None, generator=None, xtol: float = 1e-13, maxiter: int = 60,
                   overlap_min: float = 0.8, max_halvings: int = 8,
                   freq_tol: float = 1e-8) -> NeutralPoint:
    """Neutral point of branch j between tracked speeds k and k+1 (Re lam changes sign).

    Safeguarded Newton on g(U) = Re lam_j(U) with g' = Re(d lam/dU) (Eq. 37);
    a step leaving the current bracket is replaced by bisection. Converged
    when the Newton correction is below xtol * U. A root with |Im lam| <= freq_tol
    [rad/s] at neutrality is classified as divergence. Without a `stepper` one is
    built (with the structured wake `generator`, if given, for method 'targeted').
    """
    stepper = stepper or Stepper(prims, tracked.method, generator=generator)
    ends = {}
    for kk in (k, k + 1):
        lam, v, w = tracked.pair(j, kk)
        ends[kk] = (tracked.speeds[kk], np.array([lam]), v[:, None], w[:, None])
    (Ua, la, Va, Wa), (Ub, lb, Vb, Wb) = ends[k], ends[k + 1]
    ga, gb = la[0].real, lb[0].real
    if ga * gb > 0:
        raise AnalysisInputError(f"branch {j} has no sign change of Re(lam) between U={Ua} and U={Ub}")
    direction = 1 if ga < 0 else -1

    def evaluate(U):
        near_a = abs(U - Ua) <= abs(Ub - U)
        U0, l0, V0, W0 = (Ua, la, Va, Wa) if near_a else (Ub, lb, Vb, Wb)
        if U == U0:
            return l0, V0, W0, stepper.dlambda_dspeed(U, l0, V0, W0)
        steps, _ = march(stepper, U0, l0, V0, W0, U, overlap_min=overlap_min, max_halvings=max_halvings)
        if steps[-1][0] != U:
            raise AnalysisInputError(f"branch {j} stopped oscillating before U={U} during neutral refinement")
        _, l, V, W, *_ = steps[-1]
        return l, V, W, stepper.dlambda_dspeed(U, l, V, W)

    U = Ua - ga * (Ub - Ua) / (gb - ga) if gb != ga else 0.5 * (Ua + Ub)
    for _ in range(maxiter):
        l, V, W, dl = evaluate(U)
        g, dg = l[0].real, dl[0].real
        if g == 0.0:
            break
        if (g < 0) == (ga < 0):
            Ua, la, Va, Wa, ga = U, l, V, W, g
        else:
            Ub, lb, Vb, Wb, gb = U, l, V, W, g
        if dg != 0 and abs(g / dg) <= xtol * max(1.0, abs(U)):
            # converged. A round-off-sized correction may point just outside the bracket (U is
            # now one of its ends); bisecting from there would only shrink the bracket onto U
            U_new = U - g / dg
            if min(Ua, Ub) <= U_new <= max(Ua, Ub) and U_new != U:
                U = U_new
                l, V, W, dl = evaluate(U)
            break
        U_new = U - g / dg if dg != 0 else 0.5 * (Ua + Ub)
        if not min(Ua, Ub) < U_new < max(Ua, Ub):
            U_new = 0.5 * (Ua + Ub)
        done = abs(U_new - U) <= xtol * max(1.0, abs(U))
        U = U_new
        if done:
            l, V, W, dl = evaluate(U)
            break
    else:
        raise AnalysisInputError(f"neutral-speed iteration for branch {j} did not converge near U={U}")
    return NeutralPoint(branch=j, speed=float(U), frequency=float(l[0].imag), eigenvalue=complex(l[0]),
                        right=V[:, 0], left=W[:, 0], dlam_dU=complex(dl[0]), direction=direction,
                        kind="flutter" if abs(l[0].imag) > freq_tol else "divergence")


def neutral_points(prims: Primitives, tracked: TrackedBranches, *,
                   solver: TargetedSolver | None = None, generator=None, **kw) -> tuple[NeutralPoint, ...]:
    """All neutral crossings of all tracked branches, ordered by speed.

    `solver` (method 'targeted') reuses a TargetedSolver, `generator` selects the
    structured wake (as in :func:`analyses.tracking.track_branches`); other
    keywords go to :func:`refine_neutral`.
    """
    stepper = Stepper(prims, tracked.method, solver, generator=generator)
    pts = [refine_neutral(prims, tracked, j, k, stepper=stepper, **kw)
           for j in range(tracked.n_branches) for k, _ in _bracket_indices(tracked, j)]
    return tuple(sorted(pts, key=lambda p: p.speed))


def label_low_high(neutral: Mapping[int, NeutralPoint], tracked: TrackedBranches) -> dict[str, int]:
    """L/H labels (Sec. IV A): a documented, deterministic rule.

    Of the branches that reach neutrality in the sweep, the two with the lowest
    neutral speeds are labelled by their frequency at neutrality: 'L' the lower,
    'H' the higher. If only one branch reaches neutrality, its partner is the
    other tracked branch that comes closest to neutrality (largest max Re lam
    over the sweep), compared by frequency at the neutral speed (linear
    interpolation of the tracked Im lam). No neutral branch: no labels.
    """
    if not neutral:
        return {}
    order = sorted(neutral, key=lambda j: neutral[j].speed)
    if len(order) >= 2:
        a, b = order[0], order[1]
        fa, fb = neutral[a].frequency, neutral[b].frequency
    else:
        a = order[0]
        others = [j for j in range(tracked.n_branches) if j != a]
        if not others:
            return {"L": a}
        b = max(others, key=lambda j: np.nanmax(tracked.eigenvalues[j].real))
        fa = neutral[a].frequency
        ok = tracked.active(b)
        fb = float(np.interp(neutral[a].speed, tracked.speeds[ok], tracked.eigenvalues[b, ok].imag))
    return {"L": a, "H": b} if fa <= fb else {"L": b, "H": a}


def flutter_analysis(prims: Primitives, speeds, **track_kw) -> FlutterResult:
    """Track branches over `speeds` [m/s], find neutral speeds, the envelope and L/H labels.

    Keyword arguments go to :func:`analyses.tracking.track_branches` (e.g.
    method='targeted', generator=<StructuredGenerator> for a full-order wake).
    """
    if track_kw.get("method") == "targeted" and track_kw.get("solver") is None:
        # one Schur form (or one structured wake) for both stages
        track_kw = dict(track_kw, solver=TargetedSolver(prims, track_kw.get("generator")))
    tracked = track_branches(prims, speeds, **track_kw)
    ref_kw = {k: track_kw[k] for k in ("overlap_min", "max_halvings", "solver", "generator") if k in track_kw}
    crossings = neutral_points(prims, tracked, **ref_kw)
    neutral = {}
    for p in crossings:
        if p.direction > 0 and p.kind == "flutter" and p.branch not in neutral:
            neutral[p.branch] = p
    div = divergence_speeds(prims, track_kw["solver"].generator if track_kw.get("solver") else None)
    div = div[(div >= tracked.speeds[0]) & (div <= tracked.speeds[-1])]
    if neutral:
        j = min(neutral, key=lambda b: neutral[b].speed)
        Vf, wf = neutral[j].speed, abs(neutral[j].frequency)
    else:
        j, Vf, wf = None, None, None
    return FlutterResult(tracked=tracked, crossings=crossings, neutral=neutral, flutter_speed=Vf,
                         flutter_frequency=wf, controlling_branch=j,
                         labels=label_low_high(neutral, tracked),
                         divergence_speed=float(div[0]) if div.size else None)


def divergence_speeds(prims: Primitives, generator: StructuredGenerator | None = None) -> np.ndarray:
    """Static divergence speeds [m/s], ascending: the pencil has lam = 0 (Eq. 21 with x' = 0).

    With v = 0 and the wake at rest, z = -U A1^-1 B1 Nq1 q, so
    K_s q = U^2 G q with G = (D1 - C1 A1^-1 B1) Nq1; U^2 = 1/mu for the real
    positive eigenvalues mu of G q = mu K_s q. Needs an invertible A1 (a stable wake).
    With the structured form of A1, B1 (`generator`) A1^-1 B1 costs one sparse
    LU and k + k_B column solves instead of a dense n_w x n_w solve.
    """
    p = prims
    G = p.D1 @ p.Nq1
    if p.n_w and generator is not None:
        # (0 I - 1 A1)^-1 L_B = -A1^-1 L_B, and B1 Nq1 = L_B (R_B Nq1)
        G = G + p.C1 @ (generator.resolvent(0.0, 1.0).input_columns() @ (generator.input_right @ p.Nq1))
    elif p.n_w:
        try:
            G = G - p.C1 @ np.linalg.solve(p.A1, p.B1 @ p.Nq1)
        except np.linalg.LinAlgError:
            raise AnalysisInputError("A1 is singular: static divergence needs a stable wake") from None
    mu = sla.eigvals(G, p.Ks)
    mu = mu[np.isfinite(mu)]
    real = np.abs(mu.imag) <= 1e-10 * np.maximum(1.0, np.abs(mu))
    mu = mu[real & (mu.real > 0)].real
    return np.sort(1.0 / np.sqrt(mu))


@dataclass(frozen=True, eq=False)
class VgVf:
    """V-g / V-f data (Eq. 32): speeds (k,) [m/s], damping g (nb, k), frequency f (nb, k)."""

    speeds: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray


def vg_vf(tracked: TrackedBranches, omega0: float | None = None) -> VgVf:
    """g_j = Re lam / |Im lam| (NaN for real roots), f_j = |Im lam| [rad/s] or |Im lam|/omega0."""
    lam = tracked.eigenvalues
    im = np.abs(lam.imag)
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.where(im > 0, lam.real / im, np.nan)
    if omega0 is not None and not omega0 > 0:
        raise AnalysisInputError(f"omega0 must be positive, got {omega0}")
    return VgVf(speeds=tracked.speeds.copy(), damping=g, frequency=im / omega0 if omega0 else im)


def root_locus(tracked: TrackedBranches) -> tuple[np.ndarray, np.ndarray]:
    """Root-locus data: speeds (k,) [m/s] and branch eigenvalues (nb, k) [1/s]."""
    return tracked.speeds.copy(), tracked.eigenvalues.copy()
