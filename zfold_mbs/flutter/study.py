"""Single-configuration flutter study: card -> tracked branches, neutral speeds, shares (Eq. 22, 30-34, 37).

One configuration (eps_A, phi) of a card is linearized (``zfold_mbs.coupling.primitives``),
its descriptor pencil (Eq. 20-21) is swept over the card's speed range, every
oscillatory structural branch is tracked by biorthogonal overlap with the
Eq. (79) gauge (``analyses.tracking``), and each branch's first destabilizing
neutral speed Re lam_j(V_j0) = 0 is refined by Newton on the analytic
d lam/dU (Eq. 31, 37; ``analyses.flutter.refine_neutral``). The flutter speed
is the minimum over accepted crossings (Eq. 31); the two lowest neutral
branches are labelled L and H by frequency (Sec. IV A). At each branch's
evaluation point (its neutral point, or the point of the sweep where it
comes closest to neutrality when it does not cross) the study reports the
left-right block participation over {B1.., J12.., wake} (Eq. 33) and the
structural energy shares over {B1.., J12..} (Eq. 34).

Which sign changes count as crossings (docs/flutter.md, "Branch rules")
----------------------------------------------------------------------
* **Inert branches.** A branch whose damping ratio |Re lam| / |lam| stays
  below ``INERT_DAMPING`` = 1e-9 over the whole sweep has neither
  aerodynamic nor structural damping: on a flat wing with zero structural
  damping the in-plane vectors (IP) produce no normal wash (Eq. 13), so their
  Re lam is round-off (~1e-13 |lam|) and its sign flips are not crossings.
  Such branches are reported with status 'inert' and no neutral speed.
  Likewise a bracket is accepted only if one end lies above that floor.
* **Unresolved crossings.** The linear UVLM transports wake rows by the
  first-order lag of Eq. (73), 1 / (1 + s dx_w / U) per row instead of the
  exact delay exp(-s dx_w / U). The per-row phase theta = omega dx_w / U must
  stay small: a crossing with fewer than ``ROWS_PER_WAVELENGTH`` = 10 wake
  rows per shed wavelength 2 pi U / omega (theta > 2 pi / 10 = 0.63; the
  per-row transfer is then off by > 15 %) is outside the validity of the
  aerodynamic model. It is reported (status 'unresolved') but excluded from
  the envelope.

Full-order wake
---------------
With ``full_order=True`` every transported-wake state is kept and the wake is
never formed densely: the branches are tracked by the targeted solver on the
structural Schur complement with the structured generator A1 = S1 + L R,
B1 = L_in R_in (``CoupledModel.wake_generator``; ``analyses.structured``,
Eq. 72b-73), and the Eq. (22) residuals, the Eq. (33) participation (sparse
E), d lam/dU (Eq. 37) and the static divergence speeds are all applied
blockwise through ``analyses.structured_pencil``. No n x n pencil is
assembled, except for ``tangents=True``, whose primitive derivatives of the
full-order wake (Eq. 37 with dP/d mu) still use the assembled pencil.

Parameter tangents (equation after Eq. 31) use d lam/d mu of Eq. (37) with
primitive derivatives dP/d mu from central differences of primitive sets
rebuilt at mu +/- h; the reduced model projects both with the wake basis of
the centre configuration (the common-coordinate idea of Eq. 35, 78), so the
gauge of the wake coordinates does not change with mu.

Public API
----------
flutter_study(card, *, full_order=False, speeds=None, coupled=None, tangents=False) -> FlutterStudy
FlutterStudy.to_dict() / to_json()   the ``zfold flutter --json`` document
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from analyses.descriptor import Primitives, assemble, project_wake
from analyses.eigen import TargetedSolver
from analyses.eigen import residuals as pair_residuals
from analyses.flutter import FlutterResult, NeutralPoint, label_low_high, refine_neutral
from analyses.participation import energy_shares, participation, state_groups
from analyses.sensitivity import branch_tangent, dlambda_dprimitive
from analyses.tracking import Stepper, TrackedBranches, track_branches
from zfold_mbs.card import Card
from zfold_mbs.coupling.primitives import CoupledModel, coupled_model
from zfold_mbs.errors import InputError
from zfold_mbs.io import to_json

__all__ = ["BranchSummary", "FlutterStudy", "INERT_DAMPING", "ROWS_PER_WAVELENGTH", "check_card", "flutter_study",
           "full_order_neutral",
           "primitive_derivatives"]

INERT_DAMPING = 1e-9
ROWS_PER_WAVELENGTH = 10.0


@dataclass(frozen=True)
class BranchSummary:
    """One tracked branch of a flutter study.

    Attributes
    ----------
    label : 'L', 'H', or the ancestor coordinate (e.g. 'T1.1') for the other branches
    branch : index into ``FlutterStudy.result.tracked``
    ancestor : structural coordinate with the largest strain-energy share at the first speed
    status : 'crossing' (accepted neutral point), 'stable' (no crossing in the sweep),
        'inert' (no damping at all, see module docstring) or 'unresolved' (crossing
        outside the wake resolution)
    frequency_first : Im lam at the first speed [rad/s]
    neutral_speed : first destabilizing neutral speed V_j0 [m/s] or None
    neutral_frequency : Im lam at V_j0 [rad/s] or None
    evaluation_speed : speed of the shares [m/s]: V_j0, else the speed of max Re lam / |lam|
    participation : Eq. (33) shares {B1.., J12.., wake}, summing to 1
    energy : Eq. (34) shares {B1.., J12..}, summing to 1
    tangent_offset : dV_j0 / d eps_A [m/s] or None (``tangents=True`` and a crossing)
    tangent_fold : dV_j0 / d phi [m/s per rad] or None (also None without hinges)
    """

    label: str
    branch: int
    ancestor: str
    status: str
    frequency_first: float
    neutral_speed: float | None
    neutral_frequency: float | None
    evaluation_speed: float
    participation: Mapping[str, float]
    energy: Mapping[str, float]
    tangent_offset: float | None = None
    tangent_fold: float | None = None


@dataclass(frozen=True, eq=False)
class FlutterStudy:
    """Result of :func:`flutter_study` (typed; ``to_dict`` gives the CLI JSON).

    Attributes
    ----------
    coupled : CoupledModel           the linearized configuration
    primitives : Primitives          the primitive set analysed (full-order or reduced wake)
    full_order : bool
    result : FlutterResult           tracked branches and accepted neutral points (analyses)
    branches : tuple[BranchSummary]  in tracked-branch order
    residuals : dict                 max Eq. (22) residuals: 'right', 'left', 'biorth' over the
                                     sweep, 'neutral' over the neutral pairs, 'max' of all
    flutter_speed : float or None    [m/s], Eq. (31)
    flutter_frequency : float or None  |omega_f| [rad/s]
    controlling_label : str or None
    """

    coupled: CoupledModel
    primitives: Primitives
    full_order: bool
    result: FlutterResult
    branches: tuple
    residuals: Mapping[str, float]
    flutter_speed: float | None
    flutter_frequency: float | None
    controlling_label: str | None

    @property
    def card(self) -> Card:
        return self.coupled.card

    @property
    def speeds(self) -> np.ndarray:
        """Accepted sweep speeds [m/s] (input grid plus refinement points)."""
        return self.result.tracked.speeds

    def vstar(self, speed: float | None) -> float | None:
        """V* = U / (b omega0) with b = c / 2; None without reference frequency or speed."""
        return self.coupled.vstar(speed)

    def frequency_ratio(self, omega: float | None) -> float | None:
        """|omega| / omega0; None without reference frequency or frequency."""
        w0 = self.coupled.omega0
        return None if (omega is None or w0 is None) else abs(float(omega)) / w0

    @property
    def flutter_speed_vstar(self) -> float | None:
        return self.vstar(self.flutter_speed)

    @property
    def flutter_frequency_ratio(self) -> float | None:
        return self.frequency_ratio(self.flutter_frequency)

    def branch(self, label: str) -> BranchSummary:
        """The branch summary with this label ('L', 'H', or an ancestor label)."""
        for b in self.branches:
            if b.label == label:
                return b
        raise InputError(f"branch: no branch labelled {label!r} (have {', '.join(b.label for b in self.branches)})")

    def to_dict(self) -> dict:
        """The ``zfold flutter --json`` document (module docstring of zfold_mbs.app.commands.flutter)."""
        return {
            "flutter_speed_m_s": self.flutter_speed,
            "flutter_speed_vstar": self.flutter_speed_vstar,
            "flutter_frequency_rad_s": self.flutter_frequency,
            "flutter_frequency_ratio": self.flutter_frequency_ratio,
            "controlling_branch": self.controlling_label,
            "branches": [
                {"label": b.label, "ancestor": b.ancestor, "status": b.status,
                 "neutral_speed_m_s": b.neutral_speed, "neutral_frequency_rad_s": b.neutral_frequency,
                 "participation": dict(b.participation), "energy": dict(b.energy)}
                for b in self.branches
            ],
            "residuals": dict(self.residuals),
        }

    def to_json(self, **kw) -> str:
        """:meth:`to_dict` as JSON text (NaN -> null)."""
        return to_json(self.to_dict(), **kw)


# ----------------------------------------------------------------------------
# speeds and crossings
# ----------------------------------------------------------------------------
def _speed_grid(card: Card, speeds) -> np.ndarray:
    if speeds is None:
        f = card.flutter
        return np.linspace(f.speed_min, f.speed_max, f.speed_count)
    s = np.asarray(speeds, dtype=float).ravel()
    if s.size < 2 or not np.all(np.isfinite(s)) or np.any(np.diff(s) <= 0) or s[0] <= 0:
        raise InputError("speeds: need at least 2 finite, positive, strictly increasing speeds [m/s]")
    return s


def _damping_ratio(tracked: TrackedBranches, j: int) -> np.ndarray:
    """Re lam / |lam| of branch j over the sweep (NaN where the branch is no longer tracked)."""
    lam = tracked.eigenvalues[j]
    return lam.real / np.abs(lam)


def _is_inert(tracked: TrackedBranches, j: int) -> bool:
    return bool(np.nanmax(np.abs(_damping_ratio(tracked, j))) < INERT_DAMPING)


def _brackets(tracked: TrackedBranches, j: int) -> list[int]:
    """Indices k with a destabilizing sign change of Re lam_j between speeds k and k+1,
    one end above the round-off floor INERT_DAMPING |lam| (NaN entries never bracket)."""
    zeta = _damping_ratio(tracked, j)
    return [k for k in range(zeta.size - 1)
            if zeta[k] < 0 <= zeta[k + 1] and max(-zeta[k], zeta[k + 1]) > INERT_DAMPING]


def _label_low_high(neutral: Mapping[int, NeutralPoint], tracked: TrackedBranches,
                    inert: set) -> dict[str, int]:
    """L/H labels (Sec. IV A): ``analyses.flutter.label_low_high`` when two or more
    branches cross; with one crossing its partner is the non-inert branch that
    comes closest to neutrality by damping ratio max Re lam / |lam| (scale-free,
    so a high-frequency branch does not win by its size), compared by frequency
    at the neutral speed."""
    if len(neutral) != 1:
        return label_low_high(neutral, tracked)
    (a,) = neutral
    others = [j for j in range(tracked.n_branches) if j != a and j not in inert]
    if not others:
        return {"L": a}
    b = max(others, key=lambda j: np.nanmax(_damping_ratio(tracked, j)))
    ok = np.isfinite(tracked.eigenvalues[b])
    fb = float(np.interp(neutral[a].speed, tracked.speeds[ok], np.abs(tracked.eigenvalues[b, ok].imag)))
    return {"L": a, "H": b} if abs(neutral[a].frequency) <= fb else {"L": b, "H": a}


def _divergence(prims: Primitives, grid: np.ndarray, generator=None) -> dict:
    """{'divergence_speed': lowest static divergence speed in the sweep or None} when
    ``analyses.flutter`` provides it (lam = 0 of Eq. 21; never part of the flutter envelope).
    With the structured wake `generator` A1^-1 B1 is a sparse solve, not a dense one."""
    import analyses.flutter as af

    if not hasattr(af, "divergence_speeds") or "divergence_speed" not in FlutterResult.__dataclass_fields__:
        return {}
    div = af.divergence_speeds(prims, generator)
    div = div[(div >= grid[0]) & (div <= grid[-1])]
    return {"divergence_speed": float(div[0]) if div.size else None}


def _resolved(card: Card, speed: float, omega: float) -> bool:
    """Wake rows per shed wavelength 2 pi U / omega >= ROWS_PER_WAVELENGTH (Eq. 73 validity)."""
    dx = card.grid.wake_spacing * card.components[0].chord
    return 2.0 * math.pi * speed / max(abs(omega), 1e-300) >= ROWS_PER_WAVELENGTH * dx


# ----------------------------------------------------------------------------
# shares
# ----------------------------------------------------------------------------
def _shares(stepper: Stepper, coupled: CoupledModel, v: np.ndarray, w: np.ndarray):
    """Eq. (33) participation with the stepper's speed-independent E (sparse on the structured
    path) and Eq. (34) energy shares of the displacement part of v."""
    prims = stepper.prims
    groups = state_groups(prims.blocks, prims.partitions, wake=prims.n_w > 0)
    part = participation(stepper.E, v, w, groups).as_dict()
    q = v[prims.blocks.slice("q")]
    stiff = {name: coupled.structure.block_stiffness[name] for name in prims.partitions}
    if prims.n_q != coupled.structure.n_q:
        raise InputError("structure: primitives and structural model have different coordinates")
    energy = energy_shares(q, stiff).as_dict()
    return part, energy


def _neutral_residuals(stepper: Stepper, p: NeutralPoint):
    """Eq. (22) residuals of a neutral pair, without an n x n array on the structured path."""
    lam, V, W = np.array([p.eigenvalue]), p.right[:, None], p.left[:, None]
    if stepper.targeted is not None:
        return stepper.targeted.pair_residuals(p.speed, lam, V, W)
    pen = assemble(stepper.prims, p.speed)
    return pair_residuals(pen.E, pen.L, lam, V, W)


def _ancestor(coupled: CoupledModel, v: np.ndarray, n_q: int) -> str:
    q = v[:n_q]
    e = np.real(np.conj(q) * (coupled.structure.K_s @ q))
    return coupled.structure.labels[int(np.argmax(e))]


# ----------------------------------------------------------------------------
# parameter derivatives
# ----------------------------------------------------------------------------
def _rebuild(coupled: CoupledModel, full_order: bool, **conf) -> Primitives:
    card = coupled.card.with_configuration(**conf)
    cm = coupled_model(card, reduce=False)
    if full_order or coupled.wake_basis is None:
        return cm.full
    return project_wake(cm.full, coupled.wake_basis.V, coupled.wake_basis.W)


def primitive_derivatives(coupled: CoupledModel, parameter: str, *, full_order: bool = False,
                          step: float | None = None) -> dict[str, np.ndarray]:
    """dP/d mu for mu = 'offset' (eps_A, per unit) or 'fold' (phi, per rad) by central differences.

    Primitive sets are rebuilt at mu +/- h (one-sided 3-point stencil at the
    edge of the admissible range); the reduced variant projects both with the
    centre wake basis (module docstring). Default h: 1e-4 for the offset,
    0.005 deg for the fold (the primitives are smooth; the offset acts affinely
    through lever arms, so the stencil error is round-off ~1e-12 / h).
    """
    conf = coupled.card.configuration
    if parameter == "offset":
        h = 1e-4 if step is None else float(step)
        x0, lo, hi, key, to_card = conf.offset, -0.75, 0.25, "offset", (lambda x: x)
    elif parameter == "fold":
        if not coupled.card.hinges:
            raise InputError("fold: the card has no hinges, the fold angle is not a parameter")
        h = math.radians(0.005) if step is None else float(step)
        x0, lo, hi, key, to_card = conf.fold, 0.0, math.radians(90.0) - 1e-9, "fold_deg", math.degrees
    else:
        raise InputError(f"parameter: expected 'offset' or 'fold', got {parameter!r}")
    if not h > 0:
        raise InputError(f"step: must be > 0, got {h}")
    if x0 - h >= lo and x0 + h <= hi:
        pts, wts = (x0 - h, x0 + h), (-0.5 / h, 0.5 / h)
    elif x0 - h < lo:
        pts, wts = (x0, x0 + h, x0 + 2 * h), (-1.5 / h, 2.0 / h, -0.5 / h)
    else:
        pts, wts = (x0, x0 - h, x0 - 2 * h), (1.5 / h, -2.0 / h, 0.5 / h)
    sets = [_rebuild(coupled, full_order, **{key: to_card(x)}) for x in pts]
    names = ("A1", "B1", "C1", "D1", "Ddot1", "Nq1", "Nv", "Ms", "Cs", "Ks")
    return {n: sum(wt * getattr(p, n) for wt, p in zip(wts, sets)) for n in names}


# ----------------------------------------------------------------------------
# the study
# ----------------------------------------------------------------------------
def check_card(card: Card, *, full_order: bool = False) -> None:
    """Reject inputs a flutter study cannot use (beyond what ``zfold_mbs.card`` checks).

    Raises InputError for a fold angle on a card without hinges, an empty
    speed range, and a reduced study on a card without ``[reduction] wake_order``.
    """
    if not card.hinges and card.configuration.fold_deg != 0.0:
        raise InputError(f"configuration.fold_deg: {card.configuration.fold_deg:g} deg on a card without hinges "
                         "(nothing folds)")
    f = card.flutter
    if not f.speed_max > f.speed_min:
        raise InputError(f"flutter.speed_max: must exceed speed_min = {f.speed_min}, got {f.speed_max}")
    if not full_order and card.reduction.wake_order is None:
        raise InputError("reduction.wake_order: not set; the reduced study needs it (or use the full-order wake)")


def flutter_study(card: Card, *, full_order: bool = False, speeds=None, coupled: CoupledModel | None = None,
                  tangents: bool = False) -> FlutterStudy:
    """Flutter analysis of the card's configuration, used as is.

    Parameters
    ----------
    card : Card
        Configuration, grids, orders and ``[flutter]`` speed range from the card.
    full_order : bool
        Analyse the full-order wake (tracked by the targeted Schur-complement
        solver with the structured wake generator, module docstring) instead of
        the balanced reduced wake (dense eigen-solves).
    speeds : (k,) array, optional
        Sweep speeds [m/s]; default ``linspace(speed_min, speed_max, speed_count)``.
    coupled : CoupledModel, optional
        Reuse a linearized model of this card (must match its configuration).
    tangents : bool
        Also compute the branch tangents dV_j0/d eps_A and dV_j0/d phi (2 or 4
        extra linearizations).

    Returns
    -------
    FlutterStudy
    """
    # a given coupled model may carry its own reduced wake (coupled_model(..., wake_order=r))
    check_card(card, full_order=full_order or (coupled is not None and coupled.reduced is not None))
    grid = _speed_grid(card, speeds)
    if coupled is None:
        coupled = coupled_model(card, reduce=not full_order)
    elif coupled.card.configuration != card.configuration:
        raise InputError("coupled: the linearized model was built for a different configuration than the card")
    if not full_order and coupled.reduced is None:
        raise InputError("reduction.wake_order: the reduced study needs a wake order (card or coupled model)")
    prims = coupled.primitives(full_order=full_order)
    method = "targeted" if full_order else "dense"
    generator = coupled.wake_generator if full_order and prims.n_w else None
    stepper = Stepper(prims, method, generator=generator)
    tracked = track_branches(prims, grid, method=method, solver=stepper.targeted)

    neutral: dict[int, NeutralPoint] = {}
    status: dict[int, str] = {}
    for j in range(tracked.n_branches):
        if _is_inert(tracked, j):
            status[j] = "inert"
            continue
        status[j] = "stable"
        for k in _brackets(tracked, j):
            p = refine_neutral(prims, tracked, j, k, stepper=stepper)
            if getattr(p, "kind", "flutter") != "flutter":
                continue  # a real root through zero: static divergence, not a flutter crossing
            if _resolved(card, p.speed, p.frequency):
                neutral[j], status[j] = p, "crossing"
                break
            status[j] = "unresolved"
    if neutral:
        jf = min(neutral, key=lambda b: neutral[b].speed)
        Vf, wf = neutral[jf].speed, abs(neutral[jf].frequency)
    else:
        jf, Vf, wf = None, None, None
    labels = _label_low_high(neutral, tracked, {j for j, st in status.items() if st == 'inert'})
    result = FlutterResult(tracked=tracked, crossings=tuple(sorted(neutral.values(), key=lambda p: p.speed)),
                           neutral=neutral, flutter_speed=Vf, flutter_frequency=wf, controlling_branch=jf,
                           labels=labels, **_divergence(prims, grid, generator))

    dP = {}
    if tangents and neutral:
        dP["offset"] = primitive_derivatives(coupled, "offset", full_order=full_order)
        if card.hinges:
            dP["fold"] = primitive_derivatives(coupled, "fold", full_order=full_order)
    label_of = {j: lab for lab, j in labels.items()}
    summaries, neutral_res, used = [], [], set(labels)
    for j in range(tracked.n_branches):
        lam0, v0, _ = tracked.pair(j, 0)
        anc = _ancestor(coupled, v0, prims.n_q)
        label = label_of.get(j)
        if label is None:  # the ancestor names the branch; a repeated ancestor gets its index
            label = anc if anc not in used else f"{anc}#{j}"
            used.add(label)
        if j in neutral:
            p = neutral[j]
            U, v, w = p.speed, p.right, p.left
            neutral_res.append(_neutral_residuals(stepper, p))
        else:
            k = int(np.nanargmax(_damping_ratio(tracked, j)))
            U = float(tracked.speeds[k])
            _, v, w = tracked.pair(j, k)
        part, energy = _shares(stepper, coupled, v, w)
        tan = {}
        if j in neutral and dP:
            dl_dU = stepper.dlambda_dspeed(U, p.eigenvalue, v, w)
            for name, d in dP.items():
                dl = dlambda_dprimitive(prims, U, p.eigenvalue, v, w, d)
                tan[name] = float(branch_tangent(dl, dl_dU)[0])
        summaries.append(BranchSummary(
            label=label, branch=j, ancestor=anc, status=status[j],
            frequency_first=float(lam0.imag),
            neutral_speed=neutral[j].speed if j in neutral else None,
            neutral_frequency=abs(neutral[j].frequency) if j in neutral else None,
            evaluation_speed=float(U), participation=part, energy=energy,
            tangent_offset=tan.get("offset"), tangent_fold=tan.get("fold")))

    res = {key: max(getattr(r, key) for r in tracked.residuals) for key in ("right", "left", "biorth")}
    res["neutral"] = max((r.max() for r in neutral_res), default=0.0)
    res["max"] = max(res.values())
    return FlutterStudy(coupled=coupled, primitives=prims, full_order=full_order, result=result,
                        branches=tuple(summaries), residuals=res, flutter_speed=Vf, flutter_frequency=wf,
                        controlling_label=None if jf is None else label_of.get(jf, summaries[jf].label))


# ----------------------------------------------------------------------------
# full-order check of a reduced-wake neutral point
# ----------------------------------------------------------------------------
def _full_schur(coupled: CoupledModel):
    """Closure (lam, U) -> (T(lam), T'(lam)) of the full-order structural Schur complement

        T(lam) = lam^2 M_e + lam C_e + K_e - U^2 C1 (lam I - U A1)^-1 B1 (U Nq1 + lam Nv)

    from ``analyses.eigen.TargetedSolver`` with the structured wake generator
    (A1 = S1 + L R, row transport + shed-row feedback, Eq. 72b-73), so no
    dense n_w x n_w array is formed or factored."""
    solver = TargetedSolver(coupled.full, coupled.wake_generator)
    return solver.matrices


def full_order_neutral(study: FlutterStudy, label: str | None = None, *, tol: float = 1e-12,
                       maxiter: int = 40) -> tuple[float, float]:
    """Neutral point of a reduced-wake branch recomputed with the full-order wake.

    Starting from the reduced-model neutral pair of branch `label` (default:
    the controlling branch), solves Re lam(U) = 0 by secant iteration on U,
    with lam(U) from Newton on the bordered full-order Schur complement
    (:func:`_full_schur`). This validates the wake reduction at the point that
    matters (the neutral crossing) at the cost of a few sparse solves.

    Returns
    -------
    (speed [m/s], |omega| [rad/s]) of the full-order neutral point.
    """
    label = study.controlling_label if label is None else label
    if label is None:
        raise InputError("label: the study has no neutral crossing to check")
    b = study.branch(label)
    if b.neutral_speed is None:
        raise InputError(f"label: branch {label!r} has no neutral crossing")
    p = study.result.neutral[b.branch]
    T = _full_schur(study.coupled)
    x = p.right[: study.primitives.n_q].astype(complex)
    c = x / np.vdot(x, x)
    state = {"lam": complex(p.eigenvalue), "x": x}

    def lam_at(U):
        lam, x = state["lam"], state["x"]
        n = x.size
        for _ in range(maxiter):
            Tm, dT = T(lam, U)
            J = np.zeros((n + 1, n + 1), complex)
            J[:n, :n], J[:n, n], J[n, :n] = Tm, dT @ x, c.conj()
            d = np.linalg.solve(J, -np.concatenate([Tm @ x, [c.conj() @ x - 1.0]]))
            x, lam = x + d[:n], lam + d[n]
            if abs(d[n]) <= tol * abs(lam):
                state.update(lam=lam, x=x)
                return lam
        raise InputError(f"full-order Newton did not converge near lam = {lam} at U = {U}")

    U0, U1 = p.speed, p.speed * (1 + 1e-4)
    g0, g1 = lam_at(U0).real, lam_at(U1).real
    for _ in range(maxiter):
        U2 = U1 - g1 * (U1 - U0) / (g1 - g0)
        U0, g0 = U1, g1
        U1, g1 = U2, lam_at(U2).real
        if abs(U1 - U0) <= 1e-11 * U1:
            return float(U1), float(abs(state["lam"].imag))
    raise InputError(f"full-order neutral speed of branch {label!r} did not converge")
