"""The double-Hopf study of a card: curves, 1:2 point, chart check, unfolding (paper Sec. V A, V C).

Steps (each module's docstring has the details):

1. seeds: the controlling-branch switches of the plain flutter study on one
   offset slice (default eps_A = -0.25, folds 0:5:30 deg) (``seeds``);
2. the simultaneous-neutrality curve through the L->H (high-angle) seed,
   traced both ways over the offset domain on a chain of local charts, split
   into the low- and high-angle curves at its turning point in eps_A; the
   detuning zeros along the high-angle curve are located (``curves``);
3. a chart centred on the high-angle detuning zero: Newton on Eq. (38) in
   the chart (Eq. 80 with Eq. 37 Jacobians), the chart solution re-evaluated
   in the direct coupled descriptor (the Table 4 residuals), then Newton in
   the direct descriptor (``resonant``);
4. the chart's L/H eigenvalues against the direct descriptor at eight
   off-sample points of that box, and the chart's Eq. (37) actions against
   central differences of the direct descriptor at the point (``local_chart``);
5. the unfolding Jacobian and its singular values (``unfolding``).

:func:`with_vectors_per_family` gives the card with a richer structural basis
(the model-form check: run the study on it).
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from analyses.continuation import newton_scaled
from zfold_mbs.bifurcation.curves import OFFSET_DOMAIN, NeutralityCurve, neutrality_curve, split_low_high
from zfold_mbs.bifurcation.direct import DirectDescriptor
from zfold_mbs.bifurcation.local_chart import ChartDescriptor, ChartError, WingChart, chart_error, wing_chart
from zfold_mbs.bifurcation.pairs import BRANCHES
from zfold_mbs.bifurcation.resonant import BOX_WIDTHS, ResonantPoint, resonant_point
from zfold_mbs.bifurcation.seeds import Seed, slice_switches
from zfold_mbs.bifurcation.unfolding import Unfolding, unfolding
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError

__all__ = ["DoubleHopfStudy", "PAPER", "double_hopf_study", "OFF_SAMPLE_POINTS", "with_vectors_per_family"]

# the paper's values (Eq. 39, Table 4, after Eq. 45)
PAPER = {"offset": -0.2430, "fold_deg": 12.65, "vstar": 1.943, "speed_m_s": 4.945,
         "omega_L_rad_s": 4.143, "omega_H_rad_s": 8.287, "frequency_ratio_L": 0.1465, "frequency_ratio_H": 0.2931,
         "beta_L_per_s": 3.13e-7, "beta_H_per_s": -1.63e-6, "detuning": 1.47e-7,
         "singular_values_raw": [22.7600, 6.30060, 0.025411], "singular_values_scaled": [0.371058, 0.100190, 0.002538],
         "condition_scaled": 146.0}
# normalized (eps_hat, phi_hat) of the chart-error points: off the 9-point stencil
OFF_SAMPLE_POINTS = ((0.5, 0.5), (0.5, -0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, 0.0), (-0.5, 0.0), (0.0, 0.5),
                     (0.0, -0.5))


@dataclass(frozen=True, eq=False)
class DoubleHopfStudy:
    """Result of :func:`double_hopf_study`; ``to_dict`` is the double_hopf.json document."""

    card: Card
    seeds: tuple
    low: NeutralityCurve
    high: NeutralityCurve
    point: ResonantPoint | None
    chart_solution: np.ndarray | None          # (eps_A, phi [rad], V*) of the chart Newton
    chart_residuals: np.ndarray | None         # direct F at the chart solution (Table 4 residuals)
    chart: WingChart | None
    chart_check: ChartError | None
    actions_chart: np.ndarray | None           # J_F from Eq. (37) on the chart at the point
    actions_fd: np.ndarray | None              # J_F by central differences of the direct descriptor
    unfolding: Unfolding | None
    timings: dict = field(default_factory=dict)

    @property
    def actions_error(self) -> float | None:
        """max |J_chart - J_fd| / max |J_fd| (Eq. 37 on the chart against direct differences)."""
        if self.actions_chart is None:
            return None
        return float(np.max(np.abs(self.actions_chart - self.actions_fd)) / np.max(np.abs(self.actions_fd)))

    def curve_folds(self, offsets: Sequence[float]) -> list[dict]:
        """Fold angles [deg] (and V*) of the low and high curves at the given offsets."""
        rows = []
        for e in offsets:
            row = {"offset": float(e)}
            for c in (self.low, self.high):
                got = c.at_offset(e) if c.points else []
                row[f"{c.name}_fold_deg"] = math.degrees(got[0][1]) if got else None
                row[f"{c.name}_vstar"] = float(got[0][2]) if got else None
            rows.append(row)
        return rows

    def to_dict(self) -> dict:
        d: dict = {"point": None if self.point is None else self.point.to_dict()}
        if self.point is not None:
            cs, cr = self.chart_solution, self.chart_residuals
            d["point"]["chart_solution"] = {"offset": float(cs[0]), "fold_deg": math.degrees(cs[1]),
                                            "vstar": float(cs[2]),
                                            "direct_residuals": {"beta_L_over_omega0": float(cr[0]),
                                                                 "beta_H_over_omega0": float(cr[1]),
                                                                 "detuning": float(cr[2])}}
        d["curves"] = [c.to_dict() for c in (self.low, self.high)]
        d["curve_folds"] = self.curve_folds([-0.35, -0.30, -0.25, -0.20, -0.15, -0.10])
        d["seeds"] = [{"offset": s.offset, "fold_deg": math.degrees(s.fold), "vstar": s.vstar, "kind": s.kind}
                      for s in self.seeds]
        d["resonances"] = [{"curve": c.name, "offset": float(x[0]), "fold_deg": math.degrees(x[1]),
                            "vstar": float(x[2])} for c in (self.low, self.high) for x, _ in c.resonances]
        d["unfolding"] = None if self.unfolding is None else self.unfolding.to_dict()
        if self.chart is not None:
            ce = self.chart_check
            d["chart"] = {
                "center": {"offset": float(self.chart.box.center[0]),
                           "fold_deg": math.degrees(self.chart.box.center[1])},
                "half_width": {"offset": float(self.chart.box.half_width[0]),
                               "fold_deg": math.degrees(self.chart.box.half_width[1])},
                "max_eigenvalue_rel_error": ce.max_relative,
                "samples": [{"offset": float(x[0]), "fold_deg": math.degrees(x[1]), "vstar": float(x[2]),
                             "chart": {b: [lam.real, lam.imag] for b, lam in zip(BRANCHES, ch)},
                             "direct": {b: [lam.real, lam.imag] for b, lam in zip(BRANCHES, di)},
                             "rel_error": rel.tolist()}
                            for x, ch, di, rel in zip(ce.points, ce.chart, ce.direct, ce.relative)],
                "fit_residuals": self.chart.residuals,
                "actions_chart": self.actions_chart.tolist(), "actions_fd": self.actions_fd.tolist(),
                "actions_max_rel_error": self.actions_error}
        else:
            d["chart"] = None
        d["model"] = {"vectors_per_family": self.card.reduction.vectors_per_family,
                      "structural_order": self.card.structural_order, "wake_order": self.card.reduction.wake_order}
        d["paper"] = PAPER
        d["timings_s"] = dict(self.timings)
        return d


def with_vectors_per_family(card: Card, n: int) -> Card:
    """The card with `n` structural vectors per family and every elastic vector kept (model-form check)."""
    if n < 1:
        raise InputError(f"vectors_per_family: must be >= 1, got {n}")
    red = dataclasses.replace(card.reduction, vectors_per_family=int(n), structural_order=None)
    return dataclasses.replace(card, reduction=red)


def _passes(curve: NeutralityCurve, seed: Seed, tol_deg: float = 1.0) -> bool:
    """The curve crosses the seed's offset within tol_deg of the seed's (interpolated) fold."""
    if not curve.points:
        return False
    return any(abs(math.degrees(x[1] - seed.fold)) <= tol_deg for x in curve.at_offset(seed.offset))


def double_hopf_study(card: Card, *, seed_offset: float = -0.25, seed_folds_deg: Sequence[float] = tuple(range(0, 35, 5)),
                      domain: Sequence[float] = OFFSET_DOMAIN, max_boxes: int = 8) -> DoubleHopfStudy:
    """Run the whole study (module docstring). Raises InputError if the seed slice has no switch."""
    t0 = time.perf_counter()
    timings = {}
    seeds = slice_switches(card, seed_offset, seed_folds_deg)
    timings["seeds"] = time.perf_counter() - t0
    if not seeds:
        raise InputError(f"double-hopf: no switch of the controlling branch on the offset {seed_offset:g} slice "
                         f"(folds {list(seed_folds_deg)} deg); the card has no double-Hopf curve there")
    first = next((s for s in seeds if s.kind == "L->H"), seeds[0])
    t = time.perf_counter()
    curve = neutrality_curve(card, first.x, first.reference, domain=domain, max_boxes=max_boxes)
    low, high = split_low_high(curve, first.kind)
    other = next((s for s in seeds if s.kind != first.kind), None)
    if other is not None and not _passes(low if other.kind == "H->L" else high, other):
        # the two switch loci are not joined inside the domain: trace the other one on its own
        c2 = neutrality_curve(card, other.x, other.reference, domain=domain, max_boxes=max_boxes)
        got = split_low_high(c2, other.kind)
        if other.kind == "H->L":
            low = got[0] if got[0].points else low
        else:
            high = got[1] if got[1].points else high
    timings["curves"] = time.perf_counter() - t
    none = dict(point=None, chart_solution=None, chart_residuals=None, chart=None, chart_check=None,
                actions_chart=None, actions_fd=None, unfolding=None)
    if not high.resonances:
        return DoubleHopfStudy(card, tuple(seeds), low, high, timings=timings, **none)
    t = time.perf_counter()
    x_res, ci = min(high.resonances, key=lambda r: abs(r[0][0] - seed_offset))
    k = int(np.argmin(np.linalg.norm((high.x - x_res) / np.array(BOX_WIDTHS), axis=1)))
    chart = wing_chart(card, x_res[:2])
    cd = ChartDescriptor(chart, high.points[k].eigenvalues)
    nr = newton_scaled(cd.conditions, x_res, jac=cd.jacobian, scale=np.array(BOX_WIDTHS), ftol=1e-13, xtol=1e-13)
    xc = nr.x
    direct = DirectDescriptor(card, cd.pairs(xc).eigenvalues)
    chart_res = direct.pairs(xc).conditions
    point = resonant_point(card, xc, direct=direct)
    timings["point"] = time.perf_counter() - t
    t = time.perf_counter()
    cd.reference = dict(point.eigenvalues)
    off = [(*chart.box.physical(np.array(m)), point.vstar) for m in OFF_SAMPLE_POINTS]
    check = chart_error(cd, direct, off)
    J_chart = cd.jacobian(point.x)
    direct.reference = dict(point.eigenvalues)
    J_fd = direct.jacobian(point.x)
    unf = unfolding(J_chart, chart.samples)
    timings["chart_check"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    return DoubleHopfStudy(card, tuple(seeds), low, high, point, xc, chart_res, chart, check, J_chart, J_fd, unf,
                           timings)
