"""Spatial and reduced-order verification of the flutter point (paper Sec. III B-C, Eq. 24-29, Table 3).

Spatial refinement (Sec. III B)
-------------------------------
At (eps_A, phi) = (-0.20, 0) the flutter point (Eq. 31) is computed on a
common reference grid (Eq. 24: N_e = N_v = 16, N_u = 6, L_w/c = 9.6,
dx_w/c = 0.15, N_w = 64) and along three one-parameter sequences that vary
one discretization parameter with the other two at their reference values:

* structure/span: N_e = N_v = 4, 6, ..., 16 with the reference wake;
* wake length: L_w/c = 7.2, 7.5, ..., 9.6 at dx_w/c = 0.15 (N_w = 48 ... 64);
* wake spacing: N_w = 32, 36, 40, 46, 53, 64 rows over L_w/c = 9.6
  (dx_w/c = 0.3000, 0.2667, 0.2400, 0.2087, 0.1811, 0.1500).

Errors are those of Eq. (25), e_y = 100 |y - y_ref| / |y_ref| for
y = V_f* and omega_f / omega_0.

Wake-length convention. As in Table 2 (24 x 0.30 = 7.2) the wake length is
L_w/c = N_w dx_w/c with N_w the *transported* rows (``Grid.wake_length``).
``aero.linear`` uses the same count: its N_w rows span N_w dx_w, from a
quarter row behind the trailing edge, with the short newly shed segment in
front of them (see its module docstring), so every L_w of the sequences is
the modelled transported-wake length.

Full-order wakes. The reference wake has 3 x 16 x 64 = 3072 states. Each
grid point is first tracked with a balanced reduced wake of order
``spatial_wake_order`` (default 32, Eq. 26), and the neutral point of every
crossing branch (the wing's crossing rule, ``zfold_mbs.flutter.rule``, as in
``zfold flutter``) is then recomputed with the *full-order* wake
(``zfold_mbs.flutter.study.full_order_neutral``: Newton on the bordered
structural Schur complement with sparse resolvent solves, secant on U). The
reported values and errors are the full-order ones; the reduced values are
kept beside them (``reduced_vstar``), which shows at every point that the
two agree at that order.

Reduced-order convergence (Sec. III C)
--------------------------------------
On the card's own (baseline) grid at P1 = (-0.20, 30 deg), P2 = (-0.35, 60 deg),
P3 = (-0.10, 45 deg) (Eq. 28): r_s = 3..9 at r_w = 8 and r_w = 3..8 at
r_s = 9, both against (r_s, r_w) = (9, 8). For each r_s the structural model
keeps the first r_s vectors of Eq. (27) plus both hinges (its modal damping
is rebuilt on that basis) and the balanced wake basis is recomputed on its
ports; for the wake sequence one pair of gramian factors gives every order.

Total FRF error, Eq. (29). The transfer compared is the generalized
aerodynamic transfer from structural coordinates q to generalized forces
Q_a (Eq. 18b in the frequency domain),

    G_q(i w) = [U C1 (i w I - U A1)^-1 U B1 + U D1 + i w Ddot1] (U Nq1 + i w Nv),

with the direct and pressure-rate terms in their natural coordinates at every
order. Grid: reduced frequencies k = w b / U, 60 points log-spaced over
[0.01, 2], trapezoidal weights in ln k (``aero.reduction.frequency_grid``),
evaluated at the reference flutter speed (the relative error does not depend
on U: G_q(k) = U^2 F(k)). Port weights: each coordinate q_i is scaled by
M_s,ii^(-1/2) on input and output, so every entry is an aerodynamic
stiffness per unit modal mass [1/s^2] whatever the unit of q_i (m or rad).
A truncated structural model is compared on its own ports (the reference
transfer restricted to the retained coordinates).

Public API
----------
SpatialGrid, VerificationPlan.paper() / .quick(), FlutterValue
flutter_value(card, grid, wake_order=32, structure=None) -> FlutterValue
generalized_transfer(prims, speed, omega, weights) -> (n_f, n_q, n_q)
rom_point(card, offset, fold_deg, plan) -> list[RomEntry]
run_verification(card, plan, progress=None) -> Verification
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from aero.gramians import SparsePlusLowRank, gramian_factor, transpose_of
from aero.reduction import balance_factors, frequency_grid, frf_error, transfer
from analyses.descriptor import Primitives, project_wake
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError

__all__ = ["PAPER", "FlutterValue", "NoCrossing", "RomEntry", "SpatialEntry", "SpatialGrid", "Verification",
           "VerificationPlan", "error_pct", "flutter_value", "generalized_transfer", "port_weights",
           "reduced_coupled", "rom_point", "run_verification", "wake_factors"]

# Paper Sec. III, Table 3 and text (Figs. 3-7): representative errors [%].
PAPER = {
    "structure_8": {"speed": 1.0566, "frequency": 0.1098},
    "wake_length_7.2": {"speed": 0.3098, "frequency": 0.4088},
    "wake_spacing_0.30": {"speed": 0.00766, "frequency": 0.01373},
    "structural_rom": {"speed": (0.0, 2.017), "frequency": (0.0, 2.907), "frf": (0.0, 0.210)},
    "wake_rom_4": {"speed": (0.0228, 0.3129), "frequency": (0.0431, 0.1152), "frf": (0.2377, 0.3851)},
}
PAPER_POINTS = {"P1": (-0.20, 30.0), "P2": (-0.35, 60.0), "P3": (-0.10, 45.0)}  # Eq. (28)


def error_pct(y: float, ref: float) -> float:
    """Eq. (25): 100 |y - y_ref| / |y_ref| [%]."""
    return 100.0 * abs(y - ref) / abs(ref)


# ----------------------------------------------------------------------------
# plan
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SpatialGrid:
    """Beam elements = spanwise panels per component, transported wake rows N_w, spacing dx_w / c."""

    n_elements: int
    wake_rows: int
    wake_spacing: float

    @property
    def wake_length(self) -> float:
        """L_w / c = N_w dx_w / c (module docstring, wake-length convention)."""
        return self.wake_rows * self.wake_spacing

    def apply(self, card: Card) -> Card:
        """The card with this grid (chord panels unchanged, spanwise panels aligned to N_e)."""
        g = dataclasses.replace(card.grid, beam_elements=self.n_elements, span_panels=self.n_elements,
                                wake_rows=self.wake_rows, wake_spacing=self.wake_spacing)
        return dataclasses.replace(card, grid=g)


@dataclass(frozen=True)
class VerificationPlan:
    """What ``run_verification`` computes (defaults: the paper's design, :meth:`paper`).

    Attributes
    ----------
    reference : SpatialGrid            common spatial reference (Eq. 24)
    offset, fold_deg : float           spatial refinement point (eps_A, phi [deg])
    elements : tuple[int]              structural/spanwise sequence N_e = N_v
    wake_rows_length : tuple[int]      wake-length sequence: rows at the reference spacing
    wake_rows_spacing : tuple[int]     wake-spacing sequence: rows over the reference length
    spatial_wake_order : int           balanced order used to track each spatial point
    rom_points : dict name -> (eps_A, phi [deg])   Eq. (28)
    structural_orders, wake_orders : tuple[int]    r_s at r_w = rom_reference[1]; r_w at r_s = rom_reference[0]
    rom_reference : (r_s, r_w)
    baseline_wake_order : int or None  r_w whose errors Table 3 reports (None: the card's [reduction] wake_order)
    speed_count : int or None          sweep points (None: the card's [flutter] speed_count)
    is_quick : bool                    True for the :meth:`quick` subset
    """

    reference: SpatialGrid = SpatialGrid(16, 64, 0.15)
    offset: float = -0.20
    fold_deg: float = 0.0
    elements: tuple = (4, 6, 8, 10, 12, 14, 16)
    wake_rows_length: tuple = (48, 50, 52, 54, 56, 58, 60, 62, 64)
    wake_rows_spacing: tuple = (32, 36, 40, 46, 53, 64)
    spatial_wake_order: int = 32
    rom_points: dict = field(default_factory=lambda: dict(PAPER_POINTS))
    structural_orders: tuple = (3, 4, 5, 6, 7, 8, 9)
    wake_orders: tuple = (3, 4, 5, 6, 7, 8)
    rom_reference: tuple = (9, 8)
    baseline_wake_order: int | None = None
    speed_count: int | None = None
    is_quick: bool = False

    @classmethod
    def paper(cls) -> "VerificationPlan":
        """The paper's design (Sec. III B-C)."""
        return cls()

    @classmethod
    def quick(cls) -> "VerificationPlan":
        """A coarse subset for tests and CI: reference N_e = 8, L_w/c = 4.8, dx_w/c = 0.30
        (16 rows); N_e = 4, 6, 8; L_w/c = 3.0 ... 4.8 (rows 10 ... 16); dx_w/c = 0.60, 0.48,
        0.40, 0.30; ROM sequences at P1 only."""
        return cls(reference=SpatialGrid(8, 16, 0.30), elements=(4, 6, 8), wake_rows_length=(10, 12, 14, 16),
                   wake_rows_spacing=(8, 10, 12, 16), spatial_wake_order=24,
                   rom_points={"P1": PAPER_POINTS["P1"]}, is_quick=True)

    def __post_init__(self):
        ref = self.reference
        if ref.n_elements not in self.elements or ref.wake_rows not in self.wake_rows_length \
                or ref.wake_rows not in self.wake_rows_spacing:
            raise InputError("verification plan: every sequence must contain the reference grid")
        rs, rw = self.rom_reference
        if rs not in self.structural_orders or rw not in self.wake_orders:
            raise InputError(f"verification plan: rom_reference {self.rom_reference} must be in both sequences")

    def n_models(self) -> int:
        """How many models ``run_verification`` analyses (for a progress bar)."""
        grids = {g for items in self.spatial_grids().values() for _, g in items}
        return len(grids) + len(self.rom_points) * (len(self.wake_orders) + len(self.structural_orders))

    def spatial_grids(self) -> dict[str, list[tuple[float, SpatialGrid]]]:
        """Sequence name -> [(parameter value, grid)]: 'structure' (N_e), 'wake_length' (L_w/c),
        'wake_spacing' (dx_w/c)."""
        ref = self.reference
        return {
            "structure": [(float(n), SpatialGrid(n, ref.wake_rows, ref.wake_spacing)) for n in self.elements],
            "wake_length": [(rows * ref.wake_spacing, SpatialGrid(ref.n_elements, rows, ref.wake_spacing))
                            for rows in self.wake_rows_length],
            "wake_spacing": [(ref.wake_length / rows, SpatialGrid(ref.n_elements, rows, ref.wake_length / rows))
                             for rows in self.wake_rows_spacing],
        }


# ----------------------------------------------------------------------------
# one flutter value
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class FlutterValue:
    """Flutter point (Eq. 31) of one model.

    vstar : V_f* = U_f / (b omega0); frequency_ratio : omega_f / omega0; label : controlling branch;
    reduced_vstar, reduced_frequency_ratio : the balanced-wake values the full-order ones were refined
    from (equal to vstar, frequency_ratio for a reduced-order study); wake_order : that order.
    """

    vstar: float
    frequency_ratio: float
    label: str
    speed: float
    reduced_vstar: float
    reduced_frequency_ratio: float
    wake_order: int
    full_order: bool


def wake_factors(coupled):
    """(A1 operator, structural-port input B1 [Nq1, Nv / b], controllability, observability factors)."""
    lin, att, b = coupled.aero, coupled.attached, coupled.semichord
    a1 = SparsePlusLowRank(*lin.wake_generator_factors())
    b_in = lin.B1 @ np.hstack([att.N_q1, att.N_v / b])
    zc = gramian_factor(a1, b_in)
    zo = gramian_factor(transpose_of(a1), coupled.full.C1.T)
    return a1, b_in, zc, zo


def reduced_coupled(coupled, order: int, factors=None):
    """The coupled model with its reduced wake replaced by the balanced basis of `order`
    (the same structural ports as ``zfold_mbs.coupling.primitives``); `factors` from :func:`wake_factors`."""
    a1, b_in, zc, zo = wake_factors(coupled) if factors is None else factors
    basis = balance_factors(a1, b_in, coupled.full.C1, zc, zo, int(order))
    # W^T V = I to < 1e-8 up to order 64 (measured on the reference grid); 1e-6 leaves room for
    # somewhat larger orders (order 96 reaches 2e-6 and is refused)
    return dataclasses.replace(coupled, reduced=project_wake(coupled.full, basis.V, basis.W, tol=1e-6),
                               wake_basis=basis)


def _speeds(card: Card, count: int | None) -> np.ndarray:
    f = card.flutter
    return np.linspace(f.speed_min, f.speed_max, count or f.speed_count)


class NoCrossing(InputError):
    """No flutter crossing in the card's speed range (a result for a ROM/grid entry, an error
    for a reference)."""


def _missing(wake_order: int) -> FlutterValue:
    nan = float("nan")
    return FlutterValue(nan, nan, "none", nan, nan, nan, wake_order, False)


def _study(card: Card, coupled, speed_count):
    from zfold_mbs.flutter.study import flutter_study

    st = flutter_study(card, coupled=coupled, speeds=_speeds(card, speed_count))
    if st.flutter_speed is None:
        conf = card.configuration
        raise NoCrossing(f"flutter: no crossing in [{card.flutter.speed_min:g}, {card.flutter.speed_max:g}] m/s "
                         f"at offset {conf.offset:g}, fold {conf.fold_deg:g} deg; widen [flutter] speed_max")
    return st


def flutter_value(card: Card, grid: SpatialGrid | None = None, *, wake_order: int = 32, structure=None,
                  full_order: bool = True, speed_count: int | None = None) -> FlutterValue:
    """Flutter point of the card's configuration on `grid` (default: the card's grid).

    Tracked with a balanced wake of `wake_order`; with `full_order` every crossing branch is
    re-solved with the full-order wake and the envelope (Eq. 31) taken over those.
    `structure` reuses a StructuralModel built for the same N_e and configuration.
    """
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.study import full_order_neutral

    card = grid.apply(card) if grid is not None else card
    cm = coupled_model(card, reduce=False, structure=structure)
    cm = reduced_coupled(cm, wake_order)
    st = _study(card, cm, speed_count)
    w0, rv, rf = cm.omega0, st.flutter_speed_vstar, st.flutter_frequency_ratio
    if not full_order:
        return FlutterValue(rv, rf, st.controlling_label, st.flutter_speed, rv, rf, wake_order, False)
    best = None
    for b in st.branches:
        if b.status != "crossing":
            continue
        U, w = full_order_neutral(st, b.label)
        if best is None or U < best[0]:
            best = (U, w, b.label)
    U, w, label = best
    return FlutterValue(cm.vstar(U), abs(w) / w0, label, U, rv, rf, wake_order, True)


# ----------------------------------------------------------------------------
# Eq. (29)
# ----------------------------------------------------------------------------
def port_weights(Ms: np.ndarray) -> np.ndarray:
    """Port weights M_s,ii^(-1/2) (n_q,) [1/sqrt(kg) or 1/sqrt(kg m^2)] (module docstring)."""
    d = np.diag(np.asarray(Ms, dtype=float))
    if not np.all(d > 0):
        raise InputError("structure: the reduced mass matrix has a non-positive diagonal entry")
    return 1.0 / np.sqrt(d)


def generalized_transfer(prims: Primitives, speed: float, omega: np.ndarray, weights: np.ndarray,
                         a1=None) -> np.ndarray:
    """Weighted G_q(i w) of the module docstring, shape (n_f, n_q, n_q) [1/s^2].

    Parameters
    ----------
    prims : primitive set (full or reduced wake; C1, D1, Ddot1 already pulled back to Q_a).
    speed : U [m/s]; omega : (n_f,) [rad/s]; weights : (n_q,) port weights.
    a1 : optional structured operator standing for ``prims.A1`` (faster resolvents for a full wake).
    """
    p = prims
    A = p.A1 if a1 is None else a1
    g_q = transfer(A, p.B1, p.C1, p.D1, p.Ddot1, speed, omega, p_in=p.Nq1)
    g_v = transfer(A, p.B1, p.C1, p.D1, p.Ddot1, speed, omega, p_in=p.Nv)
    g = speed * g_q + 1j * np.asarray(omega)[:, None, None] * g_v
    return weights[None, :, None] * g * weights[None, None, :]


# ----------------------------------------------------------------------------
# ROM convergence at one point
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class RomEntry:
    """One reduced-order model of a ROM sequence (Sec. III C).

    point : 'P1'..; sequence : 'structural' or 'wake'; r_s, r_w : orders; value : FlutterValue;
    e_speed, e_frequency, e_frf : Eq. (25) and Eq. (29) errors [%] against (r_s, r_w)_ref.
    """

    point: str
    sequence: str
    r_s: int
    r_w: int
    value: FlutterValue
    e_speed: float
    e_frequency: float
    e_frf: float


def _frf_grid(coupled, speed: float):
    return frequency_grid(coupled.semichord, speed, k_min=0.01, k_max=2.0, count=60)


def rom_point(card: Card, name: str, offset: float, fold_deg: float, plan: VerificationPlan,
              progress: Callable[[str], None] | None = None) -> list[RomEntry]:
    """Structural and wake ROM sequences at one point of Eq. (28) on the card's grid."""
    from zfold_mbs.structure.basis import structural_model
    from zfold_mbs.coupling.primitives import coupled_model

    conf = card.with_configuration(offset=offset, fold_deg=fold_deg)
    rs_ref, rw_ref = plan.rom_reference
    n_el = 3 * conf.reduction.vectors_per_family * conf.n_components

    def model(r_s):
        c = dataclasses.replace(conf, reduction=dataclasses.replace(conf.reduction, structural_order=r_s))
        if not 1 <= r_s <= n_el:
            raise InputError(f"structural order r_s = {r_s} outside [1, {n_el}]")
        cm = coupled_model(c, reduce=False, structure=structural_model(c))
        return c, cm, wake_factors(cm)

    def value(c, cm_r, r_w, required=False):
        try:
            st = _study(c, cm_r, plan.speed_count)
        except NoCrossing:
            if required:
                raise
            return _missing(r_w)  # shown as a gap (NaN / null), as the paper shows "all finite results"
        v = st.flutter_speed_vstar, st.flutter_frequency_ratio
        return FlutterValue(v[0], v[1], st.controlling_label, st.flutter_speed, v[0], v[1], r_w, False)

    c_ref, cm_ref, fac_ref = model(rs_ref)
    ref_models = {r_w: reduced_coupled(cm_ref, r_w, fac_ref) for r_w in plan.wake_orders}
    ref_value = value(c_ref, ref_models[rw_ref], rw_ref, required=True)
    fg = _frf_grid(cm_ref, ref_value.speed)
    wts = port_weights(cm_ref.structure.M_s)
    g_ref = generalized_transfer(ref_models[rw_ref].reduced, fg.speed, fg.omega, wts)
    labels_ref = cm_ref.structure.labels

    def entry(seq, r_s, r_w, v, g, keep):
        sub = g_ref[:, keep][:, :, keep]
        return RomEntry(name, seq, r_s, r_w, v, error_pct(v.vstar, ref_value.vstar),
                        error_pct(v.frequency_ratio, ref_value.frequency_ratio), frf_error(sub, g, fg.weights))

    out = []
    all_q = np.arange(len(labels_ref))
    for r_w in plan.wake_orders:
        if progress:
            progress(f"{name} r_w={r_w}")
        cm_r = ref_models[r_w]
        v = ref_value if r_w == rw_ref else value(c_ref, cm_r, r_w)
        g = g_ref if r_w == rw_ref else generalized_transfer(cm_r.reduced, fg.speed, fg.omega, wts)
        out.append(entry("wake", rs_ref, r_w, v, g, all_q))
    for r_s in plan.structural_orders:
        if progress:
            progress(f"{name} r_s={r_s}")
        if r_s == rs_ref:
            out.append(entry("structural", r_s, rw_ref, ref_value, g_ref, all_q))
            continue
        c, cm, fac = model(r_s)
        cm_r = reduced_coupled(cm, rw_ref, fac)
        keep = np.array([labels_ref.index(lab) for lab in cm.structure.labels])
        g = generalized_transfer(cm_r.reduced, fg.speed, fg.omega, wts[keep])
        out.append(entry("structural", r_s, rw_ref, value(c, cm_r, rw_ref), g, keep))
    return out


# ----------------------------------------------------------------------------
# the whole verification
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SpatialEntry:
    """One grid of a spatial sequence: parameter value (N_e, L_w/c or dx_w/c), grid, value, Eq. (25) errors [%]."""

    sequence: str
    parameter: float
    grid: SpatialGrid
    value: FlutterValue
    e_speed: float
    e_frequency: float


@dataclass(frozen=True, eq=False)
class Verification:
    """Result of :func:`run_verification` (``to_dict`` gives ``verification.json``)."""

    plan: VerificationPlan
    card_name: str
    baseline: SpatialGrid
    baseline_wake_order: int
    reference: FlutterValue
    spatial: tuple
    rom: tuple
    timings_s: dict

    def sequence(self, name: str) -> list[SpatialEntry]:
        """Entries of spatial sequence `name` in plan order."""
        return [e for e in self.spatial if e.sequence == name]

    def rom_sequence(self, point: str, sequence: str) -> list[RomEntry]:
        return [e for e in self.rom if e.point == point and e.sequence == sequence]

    def table3(self) -> list[dict]:
        """Rows of Table 3: comparison, ours and the paper's (speed, frequency, FRF) [%]."""
        def at(seq, param):
            for e in self.sequence(seq):
                if math.isclose(e.parameter, param, rel_tol=1e-9, abs_tol=1e-9):
                    return e
            return None

        def rng(vals):
            vals = [v for v in vals if math.isfinite(v)]
            return (min(vals), max(vals)) if vals else None

        rows = []
        p, b = self.plan, self.baseline
        base = {"structure": (float(b.n_elements), f"Structural grid, N_e = N_v = {b.n_elements}", "structure_8"),
                "wake_length": (b.wake_length, f"Wake length, L_w/c = {b.wake_length:g}", "wake_length_7.2"),
                "wake_spacing": (b.wake_spacing, f"Wake spacing, dx_w/c = {b.wake_spacing:.2f}", "wake_spacing_0.30")}
        for seq, (param, name, key) in base.items():
            e = at(seq, param)
            rows.append({"comparison": f"{name} vs. common reference", "ours": None if e is None else
                         {"speed": e.e_speed, "frequency": e.e_frequency, "frf": None},
                         "paper": dict(PAPER[key], frf=None)})
        srom = [e for e in self.rom if e.sequence == "structural"]
        rows.append({"comparison": f"Structural ROM, all r_s = {min(p.structural_orders)}:{max(p.structural_orders)}, "
                                   + "-".join(sorted({e.point for e in srom})),
                     "ours": {k: rng([getattr(e, a) for e in srom]) for k, a in
                              (("speed", "e_speed"), ("frequency", "e_frequency"), ("frf", "e_frf"))},
                     "paper": PAPER["structural_rom"]})
        wrom = [e for e in self.rom if e.sequence == "wake" and e.r_w == self.baseline_wake_order]
        rows.append({"comparison": f"Baseline wake ROM, r_w = {self.baseline_wake_order}, "
                                   + "-".join(sorted({e.point for e in wrom})),
                     "ours": {k: rng([getattr(e, a) for e in wrom]) for k, a in
                              (("speed", "e_speed"), ("frequency", "e_frequency"), ("frf", "e_frf"))},
                     "paper": PAPER["wake_rom_4"]})
        return rows

    def to_dict(self) -> dict:
        def fv(v: FlutterValue) -> dict:
            return dataclasses.asdict(v)

        return {
            "card": self.card_name,
            "quick": self.plan.is_quick,
            "point": {"offset": self.plan.offset, "fold_deg": self.plan.fold_deg},
            "baseline_grid": dict(dataclasses.asdict(self.baseline), wake_length=self.baseline.wake_length),
            "reference_grid": dict(dataclasses.asdict(self.plan.reference),
                                   wake_length=self.plan.reference.wake_length),
            "reference": fv(self.reference),
            "spatial": [{"sequence": e.sequence, "parameter": e.parameter,
                         "grid": dict(dataclasses.asdict(e.grid), wake_length=e.grid.wake_length),
                         "value": fv(e.value), "e_speed_pct": e.e_speed, "e_frequency_pct": e.e_frequency}
                        for e in self.spatial],
            "rom": [{"point": e.point, "offset": self.plan.rom_points[e.point][0],
                     "fold_deg": self.plan.rom_points[e.point][1], "sequence": e.sequence, "r_s": e.r_s,
                     "r_w": e.r_w, "value": fv(e.value), "e_speed_pct": e.e_speed,
                     "e_frequency_pct": e.e_frequency, "e_frf_pct": e.e_frf} for e in self.rom],
            "frf": {"transfer": "G_q = G_a (U Nq1 + i w Nv), q -> Q_a", "k_min": 0.01, "k_max": 2.0, "count": 60,
                    "weights": "trapezoidal in ln k; ports scaled by M_s,ii^-1/2"},
            "table3": self.table3(),
            "timings_s": dict(self.timings_s),
        }


def run_verification(card: Card, plan: VerificationPlan | None = None,
                     progress: Callable[[str], None] | None = None) -> Verification:
    """Spatial refinement and ROM convergence of the module docstring.

    `progress(message)` is called before each model (for a progress bar).
    """
    from zfold_mbs.structure.basis import structural_model

    plan = VerificationPlan.paper() if plan is None else plan
    t0 = time.perf_counter()
    point = card.with_configuration(offset=plan.offset, fold_deg=plan.fold_deg)
    grids = plan.spatial_grids()
    structures: dict[int, object] = {}
    values: dict[SpatialGrid, FlutterValue] = {}

    def value_of(g: SpatialGrid) -> FlutterValue:
        if g not in values:
            if progress:
                progress(f"N_e={g.n_elements} N_w={g.wake_rows} dx={g.wake_spacing:.4f}")
            if g.n_elements not in structures:  # one structural model per N_e, reused across wakes
                structures[g.n_elements] = structural_model(g.apply(point))
            try:
                values[g] = flutter_value(point, g, wake_order=plan.spatial_wake_order,
                                          structure=structures[g.n_elements], speed_count=plan.speed_count)
            except NoCrossing:
                if g == plan.reference:
                    raise
                values[g] = _missing(plan.spatial_wake_order)
        return values[g]

    ref = value_of(plan.reference)
    spatial = []
    for seq, items in grids.items():
        for param, g in items:
            v = value_of(g)
            spatial.append(SpatialEntry(seq, param, g, v, error_pct(v.vstar, ref.vstar),
                                        error_pct(v.frequency_ratio, ref.frequency_ratio)))
    t1 = time.perf_counter()
    rom = []
    for name, (off, fold) in plan.rom_points.items():
        rom.extend(rom_point(card, name, off, fold, plan, progress))
    t2 = time.perf_counter()
    g = card.grid
    baseline = SpatialGrid(g.beam_elements, g.wake_rows, g.wake_spacing)
    rw_base = plan.baseline_wake_order or card.reduction.wake_order or plan.rom_reference[1]
    return Verification(plan=plan, card_name=card.model.name, baseline=baseline, baseline_wake_order=rw_base,
                        reference=ref, spatial=tuple(spatial),
                        rom=tuple(rom), timings_s={"spatial": t1 - t0, "rom": t2 - t1, "total": t2 - t0})
