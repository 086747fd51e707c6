"""Simultaneous-neutrality (double-Hopf) curves of the wing (paper Eq. 38, Fig. 13).

The curve beta_L = beta_H = 0 in x = (eps_A, phi [rad], V*) is traced by
pseudo-arclength continuation (``analyses.continuation.continue_curve``,
steps measured in box units (0.05, 2.5 deg, 0.05)) on a chain of local
charts (``zfold_mbs.bifurcation.local_chart``): a chart is built around the
current point, the curve is continued with the chart's exact Eq. (37)
Jacobian until it leaves that chart's box, and a new chart is centred on the
last point inside. The detuning Delta_12 of Eq. (38) is monitored; its sign
changes are located along the curve (the 1:2 resonant point, Eq. 39).

:func:`neutrality_curve` traces from a seed (a switch of the controlling
branch, ``seeds``) in both directions until the curve leaves the offset
domain (the paper's [-0.35, -0.10]) or closes. On the baseline card the low-
and high-angle curves are one curve: the valley of L control closes where
the two switch angles merge (a turning point in eps_A near -0.16), so the
traced curve is split there into 'low' (fold below the turning point's)
and 'high' (fold above) (:func:`split_low_high`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from analyses.continuation import ContinuationSettings, continue_curve, newton_scaled
from zfold_mbs.bifurcation.local_chart import ChartDescriptor, WingChart, wing_chart
from zfold_mbs.bifurcation.pairs import BRANCHES, DoubleHopfError
from zfold_mbs.bifurcation.resonant import BOX_WIDTHS
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError

__all__ = ["CurvePoint", "NeutralityCurve", "OFFSET_DOMAIN", "neutrality_curve", "split_low_high"]

OFFSET_DOMAIN = (-0.35, -0.10)
_SETTINGS = ContinuationSettings(step=0.15, min_step=1e-4, max_step=0.4, max_steps=60, ftol=1e-11, xtol=1e-11,
                                 max_turn=0.4, locate_tol=1e-10)


@dataclass(frozen=True)
class CurvePoint:
    """One point of a curve: x = (eps_A, phi [rad], V*), the L/H eigenvalues [1/s], chart index."""

    x: np.ndarray
    eigenvalues: Mapping[str, complex]
    chart: int
    omega0: float

    @property
    def frequency_ratio(self) -> dict[str, float]:
        return {b: self.eigenvalues[b].imag / self.omega0 for b in BRANCHES}

    @property
    def detuning(self) -> float:
        return (self.eigenvalues["H"].imag - 2.0 * self.eigenvalues["L"].imag) / self.omega0

    def to_dict(self) -> dict:
        f = self.frequency_ratio
        return {"offset": float(self.x[0]), "fold_deg": math.degrees(self.x[1]), "vstar": float(self.x[2]),
                "frequency_ratio_L": f["L"], "frequency_ratio_H": f["H"], "detuning": self.detuning}


@dataclass(frozen=True, eq=False)
class NeutralityCurve:
    """A traced curve: ordered points, the charts used, the located detuning zeros (x, chart index)."""

    name: str
    points: tuple
    charts: tuple
    resonances: tuple = field(default_factory=tuple)

    @property
    def x(self) -> np.ndarray:
        """(m, 3) points (eps_A, phi [rad], V*)."""
        return np.array([p.x for p in self.points])

    def descriptor(self, k: int) -> ChartDescriptor:
        """Chart descriptor of point k with its eigenvalues as reference."""
        p = self.points[k]
        return ChartDescriptor(self.charts[p.chart], p.eigenvalues)

    def at_offset(self, offset: float) -> list[np.ndarray]:
        """Points x of the curve at eps_A = offset (one per crossing of that offset), each solved by
        Newton on beta_L = beta_H = 0 for (phi, V*) in the chart of the nearer bracketing point."""
        X = self.x
        out = []
        for k in range(len(X) - 1):
            a, b = X[k, 0] - offset, X[k + 1, 0] - offset
            if a == 0 or a * b < 0 or (k == len(X) - 2 and b == 0):
                s = a / (a - b) if a != b else 0.0
                j = k if s < 0.5 else k + 1
                y = _on_offset(self.descriptor(j), offset, (1 - s) * X[k] + s * X[k + 1])
                if y is not None:
                    out.append(y)
        return out

    def to_dict(self) -> dict:
        return {"name": self.name, "points": [p.to_dict() for p in self.points]}


def _on_offset(cd: ChartDescriptor, offset: float, x0) -> np.ndarray | None:
    """Solve beta_L = beta_H = 0 for (phi, V*) at fixed eps_A = offset in a chart; None if Newton fails."""
    def F(y):
        return cd.neutrality(np.array([offset, y[0], y[1]]))

    def J(y):
        return cd.neutrality_jacobian(np.array([offset, y[0], y[1]]))[:, 1:]
    r = newton_scaled(F, np.asarray(x0, float)[1:], jac=J, scale=np.array(BOX_WIDTHS[1:]), ftol=1e-12, xtol=1e-12)
    return np.array([offset, *r.x]) if r.converged else None


def _trace(card: Card, x0, reference, direction, domain, max_boxes, settings, charts, first_chart=None):
    """Continue from x0 along `direction` over a chain of charts; returns [(x, eigenvalues, chart)], resonances."""
    x, ref, dirn = np.asarray(x0, float), dict(reference), np.asarray(direction, float)
    out, res_pts = [], []
    for k in range(max_boxes):
        if k == 0 and first_chart is not None:
            chart = first_chart
        else:
            chart = wing_chart(card, x[:2])
        charts.append(chart)
        ci = len(charts) - 1
        cd = ChartDescriptor(chart, ref)
        c, h = chart.box.center, chart.box.half_width
        lo = np.array([max(c[0] - h[0], domain[0]), max(c[1] - h[1], 0.0), 0.05])
        hi = np.array([min(c[0] + h[0], domain[1]), min(c[1] + h[1], math.radians(89.0)), 50.0])
        det = ChartDescriptor(chart, ref)

        def monitor(y, det=det, cd=cd):
            det.reference = dict(cd.reference)
            return det.detuning(y)
        cr = continue_curve(cd.neutrality, x, jac=cd.neutrality_jacobian, direction=dirn,
                            scale=np.array(BOX_WIDTHS), monitors={"detuning": monitor},
                            bounds=(lo, hi), settings=settings)
        pts, tans = cr.points, cr.tangents
        n_in = len(pts) - 1 if cr.status == "bounds" else len(pts)
        track = ChartDescriptor(chart, ref)
        start = 0 if not out else 1            # the first point repeats the previous chart's last
        for j in range(n_in):
            ev = track.pairs(pts[j]).eigenvalues
            if j >= start:
                out.append((pts[j], ev, ci))
        for e in cr.events_of("monitor"):
            if e.segment < n_in:
                res_pts.append((e.x, ci))
        if cr.status != "bounds" or n_in < 2:
            break
        exit_pt = pts[-1]
        edge = domain[0] if exit_pt[0] <= domain[0] else domain[1] if exit_pt[0] >= domain[1] else None
        if edge is not None:   # close the curve on the domain edge (Newton in this chart at eps_A = edge)
            y = _on_offset(track, edge, 0.5 * (pts[n_in - 1] + exit_pt))
            if y is not None:
                out.append((y, track.pairs(y).eigenvalues, ci))
            break
        if exit_pt[1] <= 0.0:
            break
        x, dirn, ref = pts[n_in - 1], tans[n_in - 1], dict(track.pairs(pts[n_in - 1]).eigenvalues)
    return out, res_pts


def neutrality_curve(card: Card, seed_x, reference: Mapping[str, complex], *, name: str = "curve",
                     domain: Sequence[float] = OFFSET_DOMAIN, max_boxes: int = 8,
                     settings: ContinuationSettings = _SETTINGS, first_chart: WingChart | None = None
                     ) -> NeutralityCurve:
    """Trace beta_L = beta_H = 0 from seed_x = (eps_A, phi [rad], V*) both ways (module docstring).

    Parameters
    ----------
    reference : {'L', 'H'} -> eigenvalue [1/s] near the seed.
    domain : (eps_min, eps_max) offsets where the curve is traced.
    max_boxes : charts per direction.
    first_chart : reuse a chart around the seed.
    """
    if not domain[0] < domain[1]:
        raise InputError(f"domain: need eps_min < eps_max, got {tuple(domain)}")
    charts: list = []
    fwd, r1 = _trace(card, seed_x, reference, [1.0, 0.0, 0.0], domain, max_boxes, settings, charts, first_chart)
    if not fwd:
        raise DoubleHopfError(f"neutrality curve: continuation from {list(seed_x)} failed")
    bwd, r2 = _trace(card, fwd[0][0], fwd[0][1], [-1.0, 0.0, 0.0], domain, max_boxes, settings, charts,
                     charts[0])
    seq = list(reversed(bwd[1:])) + fwd
    resonances = []
    for r in r1 + r2:   # one zero can be located in two overlapping charts: keep the first
        if all(np.max(np.abs((r[0] - q[0]) / np.array(BOX_WIDTHS))) > 0.1 for q in resonances):
            resonances.append(r)
    w0 = float(card.model.omega0)
    pts = tuple(CurvePoint(np.asarray(x, float), dict(ev), ci, w0) for x, ev, ci in seq)
    return NeutralityCurve(name, pts, tuple(charts), tuple(resonances))


def split_low_high(curve: NeutralityCurve, kind: str = "L->H") -> tuple[NeutralityCurve, NeutralityCurve]:
    """Split at the point of largest offset (the turning point in eps_A joining the two switch loci):
    points with fold below it form 'low', above it 'high'; each ordered by offset. A curve without an
    interior offset maximum is one locus only: 'low' if its seed was an H->L switch (`kind`), else
    'high'; the other is returned empty."""
    X = curve.x
    k = int(np.argmax(X[:, 0]))
    ends = (0, len(X) - 1)
    if k in ends:
        pts = tuple(sorted(curve.points, key=lambda p: p.x[0]))
        whole = NeutralityCurve("low" if kind == "H->L" else "high", pts, curve.charts, curve.resonances)
        empty = NeutralityCurve("high" if kind == "H->L" else "low", (), curve.charts)
        return (whole, empty) if kind == "H->L" else (empty, whole)
    a, b = curve.points[:k + 1], curve.points[k:]
    if np.mean([p.x[1] for p in a]) > np.mean([p.x[1] for p in b]):
        a, b = b, a
    low = tuple(sorted(a, key=lambda p: p.x[0]))
    high = tuple(sorted(b, key=lambda p: p.x[0]))
    fold_turn = X[k, 1]
    r_low = tuple(r for r in curve.resonances if r[0][1] <= fold_turn)
    r_high = tuple(r for r in curve.resonances if r[0][1] > fold_turn)
    return (NeutralityCurve("low", low, curve.charts, r_low), NeutralityCurve("high", high, curve.charts, r_high))
