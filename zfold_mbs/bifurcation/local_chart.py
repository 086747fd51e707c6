"""Local common-coordinate descriptor of the wing (paper Eq. 35-37, Appendix E, Eq. 78).

Over a box around mu_0 = (eps_0, phi_0) with the paper's normalization

    eps_hat = (eps_A - eps_0) / 0.05,    phi_hat = (phi - phi_0) / 2.5 deg,

the wing is linearized at the 9 points of the tensor stencil {-1, 0, 1}^2
(``analyses.chart``). Each sample's balanced wake (``coupled_model``, on the
structural ports) supplies (V_a, W_a, Sigma_a); the weighted collections of
Eq. (78) are biorthogonally factored into one fixed wake coordinate
(``aero.reduction.common_basis``, W_w^T V_w = I_4, Eq. 35), and every sample's
A1, B1, C1 is projected into it. D1, Ddot1, N_q1, N_v, M_s, C_s, K_s stay in
their natural coordinates. Each member of the primitive set P is then fitted
by the total-degree-two chart of Eq. (36) (least squares on 9 samples for 6
coefficients; the fit residual is reported per primitive). The speed factors
and the assembly of Eq. (20)-(21) stay exact (``analyses.descriptor``).

:class:`ChartDescriptor` evaluates the L and H pairs of the chart pencil at
x = (eps_A, phi [rad], V*) and their exact actions d lam / d(eps_A, phi, V*)
by Eq. (37) with the chart derivatives (``analyses.chart.pencil_actions``);
the same interface as the direct descriptor (``zfold_mbs.bifurcation.direct``)
with analytic instead of finite-difference Jacobians.

:func:`chart_error` compares the chart's L and H eigenvalues with the
direct coupled descriptor at off-sample points of the box.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from aero.reduction import common_basis
from analyses.chart import ChartBox, ChartSet, eigenvalue_action, fit_chart_set, pencil_actions, stencil
from analyses.descriptor import PRIMITIVE_NAMES, Primitives, assemble, project_wake
from zfold_mbs.bifurcation.direct import DirectDescriptor
from zfold_mbs.bifurcation.pairs import BRANCHES, CriticalPairs, DoubleHopfError, critical_pairs, follows
from zfold_mbs.card import Card
from zfold_mbs.coupling.primitives import coupled_model
from zfold_mbs.errors import InputError

__all__ = ["CHART_HALF_WIDTHS", "ChartDescriptor", "ChartError", "WingChart", "chart_error", "wing_chart"]

CHART_HALF_WIDTHS = (0.05, math.radians(2.5))   # eps_A, phi [rad] (Eq. 36)


@dataclass(frozen=True, eq=False)
class WingChart:
    """The primitive chart of one box.

    Attributes
    ----------
    card : Card
    charts : ChartSet               Eq. (36) charts of P over (eps_A, phi [rad])
    wake_V, wake_W : (n_w, r_w)     the common wake coordinate (Eq. 35, 78)
    samples : (9, 2)                stencil points (eps_A, phi [rad])
    common_singular_values : (k,)   of the pooled collection (Eq. 78)
    omega0, semichord : float
    """

    card: Card
    charts: ChartSet
    wake_V: np.ndarray
    wake_W: np.ndarray
    samples: np.ndarray
    common_singular_values: np.ndarray
    omega0: float
    semichord: float

    @property
    def box(self) -> ChartBox:
        return self.charts.box

    @property
    def residuals(self) -> dict[str, float]:
        """Relative least-squares residual of each primitive's fit."""
        return self.charts.residuals

    def primitives(self, mu) -> Primitives:
        """Chart primitive set at mu = (eps_A, phi [rad])."""
        return Primitives(**self.charts.evaluate(np.asarray(mu, dtype=float)))

    def contains(self, mu, margin: float = 1.0) -> bool:
        """mu inside the box scaled by `margin` (normalized coordinates within +-margin)."""
        return bool(np.all(np.abs(self.box.normalize(np.asarray(mu, dtype=float))) <= margin + 1e-12))


def wing_chart(card: Card, center, half_width: Sequence[float] = CHART_HALF_WIDTHS) -> WingChart:
    """Linearize the 9 stencil configurations of the box around center = (eps_0, phi_0 [rad]) and fit.

    Raises InputError when the card has no wake order (the common coordinate needs one).
    """
    r_w = card.reduction.wake_order
    if r_w is None:
        raise InputError("reduction.wake_order: the local chart needs a wake order")
    if card.model.omega0 is None:
        raise InputError("model.reference_frequency_hz: the double-Hopf analysis needs omega0")
    box = ChartBox(np.asarray(center, dtype=float), np.asarray(half_width, dtype=float))
    pts = box.physical(stencil(2, "tensor"))
    models = [coupled_model(card.with_configuration(offset=float(e), fold_deg=math.degrees(f))) for e, f in pts]
    basis = common_basis([m.wake_basis for m in models], int(r_w))
    data = {name: [] for name in PRIMITIVE_NAMES}
    for m in models:
        p = project_wake(m.full, basis.V, basis.W)
        for name in PRIMITIVE_NAMES:
            data[name].append(np.asarray(getattr(p, name)))
    charts = fit_chart_set(box, {k: np.array(v) for k, v in data.items()}, "tensor")
    return WingChart(card=card, charts=charts, wake_V=basis.V, wake_W=basis.W, samples=pts,
                     common_singular_values=basis.singular_values, omega0=float(card.model.omega0),
                     semichord=0.5 * card.components[0].chord)


class ChartDescriptor:
    """(eps_A, phi [rad], V*) -> L/H pairs of the chart pencil, with Eq. (37) actions.

    Same interface as :class:`zfold_mbs.bifurcation.direct.DirectDescriptor`
    (``pairs``, ``conditions``, ``neutrality``, ``jacobian``); the reference
    eigenvalues follow the last evaluation.
    """

    def __init__(self, chart: WingChart, reference: Mapping[str, complex]):
        self.chart = chart
        self.omega0 = chart.omega0
        self.semichord = chart.semichord
        self.reference = {b: complex(reference[b]) for b in BRANCHES}

    def speed(self, vstar: float) -> float:
        return float(vstar) * self.semichord * self.omega0

    def _eval(self, x, update=True, actions=True):
        e, f, v = (float(t) for t in np.asarray(x, dtype=float))
        if actions:
            act = pencil_actions(self.chart.charts, np.array([e, f]), self.speed(v))
            E, L = act.E, act.L
        else:   # the pencil only: no derivative blocks
            act = None
            pen = assemble(self.chart.primitives((e, f)), self.speed(v))
            E, L = pen.E, pen.L
        got = critical_pairs(E, L, self.reference, self.omega0)
        if update and follows(self.reference, got.eigenvalues, self.omega0):
            self.reference = dict(got.eigenvalues)
        return act, got

    def pairs(self, x, *, update: bool = True) -> CriticalPairs:
        return self._eval(x, update, actions=False)[1]

    def eigenvalue_actions(self, x) -> dict[str, np.ndarray]:
        """{'L', 'H'} -> d lam / d(eps_A, phi [rad], V*) (3,) complex [1/s per unit] (Eq. 37)."""
        act, got = self._eval(x)
        scale = np.array([1.0, 1.0, self.semichord * self.omega0])   # dU/dV*
        return {b: eigenvalue_action(act, got.eigenvalues[b], got.right[b], got.left[b]) * scale
                for b in BRANCHES}

    def conditions(self, x) -> np.ndarray:
        """Eq. (38) F at x; NaN when L and H cannot be told apart there (a rejected continuation step)."""
        try:
            return self.pairs(x).conditions
        except DoubleHopfError:
            return np.full(3, np.nan)

    def neutrality(self, x) -> np.ndarray:
        return self.conditions(x)[:2]

    def detuning(self, x) -> float:
        return float(self.pairs(x, update=False).conditions[2])

    def jacobian(self, x) -> np.ndarray:
        """dF/d(eps_A, phi [rad], V*) (3, 3) of Eq. (38) from Eq. (37), units of omega_0 per unit."""
        d = self.eigenvalue_actions(x)
        return np.vstack([d["L"].real, d["H"].real, d["H"].imag - 2.0 * d["L"].imag]) / self.omega0

    def neutrality_jacobian(self, x) -> np.ndarray:
        return self.jacobian(x)[:2]


@dataclass(frozen=True)
class ChartError:
    """Chart against direct descriptor at off-sample points.

    points : (k, 3) (eps_A, phi [rad], V*); chart, direct : (k, 2) complex lam_L, lam_H [1/s];
    relative : (k, 2) |lam_chart - lam_direct| / |lam_direct|; max_relative : float
    """

    points: np.ndarray
    chart: np.ndarray
    direct: np.ndarray
    relative: np.ndarray

    @property
    def max_relative(self) -> float:
        return float(np.max(self.relative))


def chart_error(chart_desc: ChartDescriptor, direct: DirectDescriptor, points) -> ChartError:
    """L, H eigenvalues of chart and direct descriptor at `points` (k, 3) = (eps_A, phi [rad], V*)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    c_ref, d_ref = dict(chart_desc.reference), dict(direct.reference)
    ch, di = [], []
    for x in pts:
        chart_desc.reference, direct.reference = dict(c_ref), dict(d_ref)
        a = chart_desc.pairs(x, update=False).eigenvalues
        b = direct.pairs(x, update=False).eigenvalues
        ch.append([a[k] for k in BRANCHES])
        di.append([b[k] for k in BRANCHES])
    ch, di = np.array(ch), np.array(di)
    chart_desc.reference, direct.reference = c_ref, d_ref
    return ChartError(pts, ch, di, np.abs(ch - di) / np.abs(di))
