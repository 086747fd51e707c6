"""Neutral speeds, flutter envelope, L/H labels, V-g/V-f and root-locus data (Eq. 30-32).

A branch-specific neutral speed V_j0 solves Re lam_j(V) = 0 (Eq. 30-31). It
is bracketed on the tracked sweep and refined by safeguarded Newton
iteration with the analytic d lam/dU of Eq. (37); the eigenpair at every
trial speed is re-found by continuation (:func:`analyses.tracking.march`)
from the nearer bracket end, so the root finder never switches branch. The
flutter envelope is the minimum neutral speed (Eq. 31); the branch that
attains it is the controlling branch. V-g and V-f data follow Eq. (32):
g_j = Re lam_j / |Im lam_j|, f_j = |Im lam_j| (divided by omega_0 if given).

The crossing rule (one definition, :class:`CrossingRule`): a sign change of
Re lam_j between two sweep speeds is a flutter crossing when it is
destabilizing, the branch is not inert (its damping ratio |Re lam| / |lam|
stays above a round-off floor somewhere in the sweep, and one bracket end
lies above it), the refined neutral root is oscillatory (|Im lam| above a
divergence threshold; a real root through zero is static divergence) and,
when a wake row length is given, the shed wavelength 2 pi U / |omega| spans
at least ``rows_per_wavelength`` wake rows. The resolution test is applied
to the bracket ends *before* the Newton refinement, so clearly unresolved
high-frequency sign changes cost nothing (:func:`first_crossings`).
L/H naming (one definition, :func:`name_low_high`): of the crossing
branches the two with the lowest neutral speeds, L the lower neutral
frequency; with one crossing its partner is the candidate branch closest to
neutrality, compared at the crossing's neutral speed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

import numpy as np
import scipy.linalg as sla

from analyses.descriptor import Primitives
from analyses.eigen import TargetedSolver
from analyses.errors import AnalysisFailure, AnalysisInputError
from analyses.structured import StructuredGenerator
from analyses.tracking import TrackedBranches, Stepper, march, track_branches

__all__ = [
    "INERT_DAMPING",
    "NeutralPoint",
    "FlutterResult",
    "CrossingRule",
    "first_crossings",
    "refine_neutral",
    "neutral_points",
    "name_low_high",
    "tracked_frequency",
    "label_low_high",
    "flutter_analysis",
    "divergence_speeds",
    "VgVf",
    "vg_vf",
    "root_locus",
]

#: damping-ratio floor |Re lam| / |lam| of an inert branch: an undamped branch without normal
#: wash has round-off Re lam (~1e-13 |lam|), so its sign flips stay below it
#: (``CrossingRule(inert_damping=INERT_DAMPING)``; the rule's own default 0 disables the test)
INERT_DAMPING = 1e-9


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


@dataclass(frozen=True)
class CrossingRule:
    """Which sign changes of Re lam are flutter crossings (module docstring).

    Attributes
    ----------
    inert_damping : float
        Damping-ratio floor [-]. A branch with |Re lam| / |lam| below it over the
        whole sweep is inert (round-off sign flips, no crossing); a bracket is
        accepted only if one of its ends lies above it. 0 disables the test.
    divergence_frequency : float
        [rad/s] a refined neutral root with |Im lam| at or below it is static
        divergence, never a flutter crossing.
    row_length : float or None
        Wake row length dx_w [m] of a transported wake with a per-row lag
        (Eq. 73); None disables the resolution test.
    rows_per_wavelength : float
        Minimum wake rows per shed wavelength 2 pi U / |omega| of an accepted crossing.
    frequency_slack : float
        Relative change of |omega| allowed between a bracket end and the neutral
        root in the pre-refinement resolution test: a bracket is skipped unrefined
        only when even (1 - slack) min |omega_end| at the faster end is unresolved.
    """

    inert_damping: float = 0.0
    divergence_frequency: float = 1e-8
    row_length: float | None = None
    rows_per_wavelength: float = 10.0
    frequency_slack: float = 0.25

    def __post_init__(self):
        for name in ("inert_damping", "divergence_frequency"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) >= 0):
                raise AnalysisInputError(f"{name}: must be finite and >= 0, got {getattr(self, name)}")
        if self.row_length is not None and not (math.isfinite(self.row_length) and self.row_length > 0):
            raise AnalysisInputError(f"row_length: must be > 0 or None, got {self.row_length}")
        if not (math.isfinite(self.rows_per_wavelength) and self.rows_per_wavelength > 0):
            raise AnalysisInputError(f"rows_per_wavelength: must be > 0, got {self.rows_per_wavelength}")
        if not 0.0 <= self.frequency_slack < 1.0:
            raise AnalysisInputError(f"frequency_slack: must lie in [0, 1), got {self.frequency_slack}")

    @staticmethod
    def damping_ratio(tracked: TrackedBranches, j: int) -> np.ndarray:
        """Re lam / |lam| of branch j over the sweep, (k,) (NaN where it is no longer tracked)."""
        lam = tracked.eigenvalues[j]
        with np.errstate(divide="ignore", invalid="ignore"):
            return lam.real / np.abs(lam)

    def is_inert(self, tracked: TrackedBranches, j: int) -> bool:
        """|Re lam| / |lam| < inert_damping over the whole sweep (never with inert_damping = 0)."""
        return bool(np.nanmax(np.abs(self.damping_ratio(tracked, j))) < self.inert_damping)

    def brackets(self, tracked: TrackedBranches, j: int) -> list[int]:
        """Indices k with a destabilizing sign change of Re lam_j between speeds k and k+1
        (Re lam_k < 0 <= Re lam_k+1), one end above the floor (NaN entries never bracket)."""
        zeta = self.damping_ratio(tracked, j)
        return [k for k in range(zeta.size - 1)
                if zeta[k] < 0 <= zeta[k + 1] and max(-zeta[k], zeta[k + 1]) > self.inert_damping]

    def resolved(self, speed: float, omega: float) -> bool:
        """Wake rows per shed wavelength 2 pi U / |omega| >= rows_per_wavelength (True without row_length)."""
        if self.row_length is None:
            return True
        return 2.0 * math.pi * speed / max(abs(omega), 1e-300) >= self.rows_per_wavelength * self.row_length

    def bracket_resolvable(self, tracked: TrackedBranches, j: int, k: int) -> bool:
        """False when the neutral root between speeds k, k+1 cannot be resolved (checked before refining):
        the faster end's speed with the bracket's lowest |omega| reduced by frequency_slack is unresolved."""
        if self.row_length is None:
            return True
        w = np.abs(tracked.eigenvalues[j, k:k + 2].imag)
        return self.resolved(float(tracked.speeds[k + 1]), (1.0 - self.frequency_slack) * float(w.min()))

    def classify(self, p: "NeutralPoint") -> str:
        """'crossing', 'divergence' (|Im lam| <= divergence_frequency) or 'unresolved' for a refined root."""
        if abs(p.eigenvalue.imag) <= self.divergence_frequency:
            return "divergence"
        return "crossing" if self.resolved(p.speed, p.frequency) else "unresolved"


def first_crossings(prims: Primitives, tracked: TrackedBranches, rule: CrossingRule | None = None, *,
                    stepper: Stepper | None = None, generator=None,
                    **refine_kw) -> tuple[dict[int, NeutralPoint], dict[int, str]]:
    """Each branch's first flutter crossing under `rule` and each branch's status.

    Returns (neutral, status): neutral maps branch -> its first accepted
    (destabilizing, resolved, oscillatory) NeutralPoint; status maps every
    branch to 'crossing', 'stable' (no accepted crossing), 'inert' or
    'unresolved' (only unresolved sign changes). Brackets that the rule finds
    unresolvable from the sweep are not refined. Keywords go to :func:`refine_neutral`.
    """
    rule = rule or CrossingRule()
    stepper = stepper or Stepper(prims, tracked.method, generator=generator)
    neutral: dict[int, NeutralPoint] = {}
    status: dict[int, str] = {}
    for j in range(tracked.n_branches):
        if rule.is_inert(tracked, j):
            status[j] = "inert"
            continue
        status[j] = "stable"
        for k in rule.brackets(tracked, j):
            if not rule.bracket_resolvable(tracked, j, k):
                status[j] = "unresolved"
                continue
            p = refine_neutral(prims, tracked, j, k, stepper=stepper, **refine_kw)
            kind = rule.classify(p)
            if kind == "crossing":
                neutral[j], status[j] = p, "crossing"
                break
            if kind == "unresolved":
                status[j] = "unresolved"
    return neutral, status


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
            raise AnalysisFailure(f"branch {j} stopped oscillating before U={U} during neutral refinement")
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
        raise AnalysisFailure(f"neutral-speed iteration for branch {j} did not converge near U={U}")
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


def name_low_high(neutral_speed, neutral_frequency, closeness, compare_frequency: Callable[[float], np.ndarray],
                  candidates=None) -> dict[str, int]:
    """L/H naming (Sec. IV A), the one rule; arrays are per branch, (nb,).

    Of the branches with a finite `neutral_speed` the two lowest are named by
    |neutral_frequency|: 'L' the lower, 'H' the higher. With one crossing
    branch a, its partner b is the candidate (default: every other branch) of
    largest `closeness` (how near it comes to neutrality), and the two are
    compared by ``compare_frequency(V_a0)`` (nb,), the branch frequencies at
    a's neutral speed. No crossing: {}. No partner: {'L': a}.
    """
    vs = np.asarray(neutral_speed, dtype=float)
    crossing = sorted((j for j in range(vs.size) if np.isfinite(vs[j])), key=lambda j: vs[j])
    if not crossing:
        return {}
    if len(crossing) >= 2:
        a, b = crossing[:2]
        fa, fb = abs(neutral_frequency[a]), abs(neutral_frequency[b])
    else:
        a = crossing[0]
        pool = range(vs.size) if candidates is None else candidates
        others = [j for j in pool if j != a]
        if not others:
            return {"L": a}
        b = max(others, key=lambda j: closeness[j])
        f = compare_frequency(float(vs[a]))
        fa, fb = abs(f[a]), abs(f[b])
    return {"L": a, "H": b} if fa <= fb else {"L": b, "H": a}


def tracked_frequency(tracked: TrackedBranches) -> Callable[[float], np.ndarray]:
    """U -> (nb,) |Im lam_j(U)| [rad/s] by linear interpolation of each branch's tracked samples."""
    def at(U: float) -> np.ndarray:
        out = np.full(tracked.n_branches, np.nan)
        for j in range(tracked.n_branches):
            ok = np.isfinite(tracked.eigenvalues[j])
            if ok.any():
                out[j] = float(np.interp(U, tracked.speeds[ok], np.abs(tracked.eigenvalues[j, ok].imag)))
        return out
    return at


def label_low_high(neutral: Mapping[int, NeutralPoint], tracked: TrackedBranches, *,
                   exclude=(), closeness: str = "real_part") -> dict[str, int]:
    """L/H labels of tracked branches by :func:`name_low_high`.

    `closeness` measures how near a non-crossing branch comes to neutrality:
    'real_part' (max Re lam over the sweep) or 'damping_ratio' (max Re lam /
    |lam|, scale-free, so a high-frequency branch does not win by its size).
    Branches in `exclude` (e.g. inert ones) are never partners. A lone crossing
    is compared with its partner at its neutral speed: its own neutral frequency
    against the partner's interpolated tracked frequency.
    """
    nb = tracked.n_branches
    speed, freq = np.full(nb, np.nan), np.full(nb, np.nan)
    for j, p in neutral.items():
        speed[j], freq[j] = p.speed, p.frequency
    lam = tracked.eigenvalues
    if closeness == "real_part":
        score = np.nanmax(lam.real, axis=1)
    elif closeness == "damping_ratio":
        with np.errstate(divide="ignore", invalid="ignore"):
            score = np.nanmax(lam.real / np.abs(lam), axis=1)
    else:
        raise AnalysisInputError(f"closeness: expected 'real_part' or 'damping_ratio', got {closeness!r}")
    interp = tracked_frequency(tracked)

    def compare(U):
        f = interp(U)
        f[np.isfinite(speed)] = np.abs(freq[np.isfinite(speed)])
        return f
    return name_low_high(speed, freq, score, compare, candidates=[j for j in range(nb) if j not in set(exclude)])


def flutter_analysis(prims: Primitives, speeds, *, rule: CrossingRule | None = None, **track_kw) -> FlutterResult:
    """Track branches over `speeds` [m/s], find neutral speeds, the envelope and L/H labels.

    ``crossings`` holds every refined sign change of every branch; ``neutral`` each
    branch's first one that `rule` accepts (default :class:`CrossingRule`: destabilizing
    and oscillatory). Other keyword arguments go to :func:`analyses.tracking.track_branches`
    (e.g. method='targeted', generator=<StructuredGenerator> for a full-order wake).
    """
    rule = rule or CrossingRule()
    if track_kw.get("method") == "targeted" and track_kw.get("solver") is None:
        # one Schur form (or one structured wake) for both stages
        track_kw = dict(track_kw, solver=TargetedSolver(prims, track_kw.get("generator")))
    tracked = track_branches(prims, speeds, **track_kw)
    ref_kw = {k: track_kw[k] for k in ("overlap_min", "max_halvings", "solver", "generator") if k in track_kw}
    crossings = neutral_points(prims, tracked, **ref_kw)
    inert = {j for j in range(tracked.n_branches) if rule.is_inert(tracked, j)}
    neutral = {}
    for p in crossings:
        if (p.direction > 0 and p.branch not in neutral and p.branch not in inert
                and rule.classify(p) == "crossing"):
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
                         labels=label_low_high(neutral, tracked, exclude=inert),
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
