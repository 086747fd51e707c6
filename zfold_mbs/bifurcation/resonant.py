"""The 1:2 resonant double-Hopf point (paper Eq. 38-39, Table 4, Eq. 80).

Solves F(x) = [beta_L, beta_H, omega_H - 2 omega_L] / omega_0 = 0 for
x = (eps_A, phi [rad], V*) by the column-scaled Newton method of Eq. (80)
(``analyses.continuation.newton_scaled``, columns scaled by the local box
widths (0.05, 2.5 deg, 0.05)) in the **direct** coupled descriptor
(``zfold_mbs.bifurcation.direct``: every configuration linearized afresh
with its own balanced wake, exactly the ``zfold flutter --offset --fold``
model), with central-difference Jacobians. A start from the local chart
(``zfold_mbs.bifurcation.local_chart``) converges in one or two steps.

The result carries everything a normal-form reduction at the point needs:
the configuration's coupled model and reduced primitives, the speed, and the
L and H eigenpairs normalized by Eq. (22) (w^H E v = 1, right vectors of unit
norm with the largest entry real positive), plus the nondegeneracy checks of
Sec. V A (separation of the two pairs from the rest of the spectrum, the
largest real part of the remaining spectrum).

Public API
----------
resonant_point(card, start=None, *, reference=None, ...) -> ResonantPoint
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from analyses.continuation import newton_scaled
from analyses.descriptor import Pencil, Primitives, assemble
from zfold_mbs.bifurcation.direct import DirectDescriptor
from zfold_mbs.bifurcation.pairs import BRANCHES, CriticalPairs, DoubleHopfError
from zfold_mbs.card import Card
from zfold_mbs.coupling.primitives import CoupledModel
from zfold_mbs.errors import InputError

__all__ = ["BOX_WIDTHS", "HIGH_ANGLE_START", "ResonantPoint", "resonant_point", "point_from_pairs"]

# local box half-widths of (eps_A, phi [rad], V*): the chart normalization of Eq. (36) and a V* width
BOX_WIDTHS = (0.05, math.radians(2.5), 0.05)
# default start on the high-angle curve of the baseline card: its L->H switch on the -0.25 slice
HIGH_ANGLE_START = (-0.25, math.radians(14.5), 2.06)


@dataclass(frozen=True, eq=False)
class ResonantPoint:
    """The 1:2 double-Hopf point evaluated in the direct coupled descriptor (Table 4).

    Attributes
    ----------
    offset : eps_A
    fold : phi [rad]
    vstar : V* = U / (b omega_0)
    speed : U [m/s]
    eigenvalues : {'L', 'H'} -> lam = beta + i omega [1/s]
    right, left : {'L', 'H'} -> (n,) eigenvectors of the pencil at the point, w^H E v = 1 (Eq. 22)
    coupled : CoupledModel      the configuration's linearization (``coupled.reduced`` is analysed)
    conditions : (3,)           F of Eq. (38) [beta_L, beta_H, Delta_12] in units of omega_0 (residuals)
    separation : float          min distance of lam_L, lam_H to any other eigenvalue / omega_0
    spectral_gap : float        largest real part of the remaining spectrum / omega_0
    omega0 : float              [rad/s]
    iterations : int            Newton iterations
    others : (m,) complex       remaining eigenvalues [1/s]
    """

    offset: float
    fold: float
    vstar: float
    speed: float
    eigenvalues: Mapping[str, complex]
    right: Mapping[str, np.ndarray]
    left: Mapping[str, np.ndarray]
    coupled: CoupledModel
    conditions: np.ndarray
    separation: float
    spectral_gap: float
    omega0: float
    iterations: int
    others: np.ndarray

    @property
    def fold_deg(self) -> float:
        return math.degrees(self.fold)

    @property
    def x(self) -> np.ndarray:
        """(eps_A, phi [rad], V*)."""
        return np.array([self.offset, self.fold, self.vstar])

    @property
    def card(self) -> Card:
        """The card at the point's configuration."""
        return self.coupled.card

    @property
    def primitives(self) -> Primitives:
        """Reduced-wake primitive set of the configuration (Eq. 35 with its own balanced wake)."""
        return self.coupled.reduced

    @property
    def pencil(self) -> Pencil:
        """(E, L) at the point's speed (Eq. 21)."""
        return assemble(self.primitives, self.speed)

    def frequency_ratio(self, branch: str) -> float:
        """omega_j / omega_0."""
        return self.eigenvalues[branch].imag / self.omega0

    def to_dict(self) -> dict:
        """The ``point`` entry of double_hopf.json (docs/double-hopf.md)."""
        lL, lH = self.eigenvalues["L"], self.eigenvalues["H"]
        return {"offset": self.offset, "fold_deg": self.fold_deg, "vstar": self.vstar,
                "speed_m_s": self.speed, "beta_L_per_s": lL.real, "beta_H_per_s": lH.real,
                "omega_L_rad_s": lL.imag, "omega_H_rad_s": lH.imag,
                "frequency_ratio_L": self.frequency_ratio("L"), "frequency_ratio_H": self.frequency_ratio("H"),
                "detuning": float(self.conditions[2]), "separation": self.separation,
                "spectral_gap": self.spectral_gap, "iterations": self.iterations}


def point_from_pairs(direct: DirectDescriptor, x, pairs: CriticalPairs, iterations: int = 0) -> ResonantPoint:
    """Wrap the pairs found at x = (eps_A, phi [rad], V*) as a :class:`ResonantPoint`."""
    e, f, v = (float(t) for t in x)
    return ResonantPoint(offset=e, fold=f, vstar=v, speed=direct.speed(v),
                         eigenvalues=dict(pairs.eigenvalues), right=dict(pairs.right), left=dict(pairs.left),
                         coupled=direct.model(e, f), conditions=pairs.conditions, separation=pairs.separation,
                         spectral_gap=pairs.spectral_gap, omega0=direct.omega0, iterations=iterations,
                         others=pairs.others)


def resonant_point(card: Card, start=None, *, reference: Mapping[str, complex] | None = None,
                   ftol: float = 1e-9, max_iter: int = 20, direct: DirectDescriptor | None = None
                   ) -> ResonantPoint:
    """Newton on beta_L = beta_H = Delta_12 = 0 in the direct coupled descriptor (Eq. 38, 80).

    Parameters
    ----------
    card : Card
    start : (eps_A, phi [rad], V*), optional
        Initial guess; default :data:`HIGH_ANGLE_START` (the baseline card's high-angle curve).
    reference : {'L', 'H'} -> eigenvalue [1/s], optional
        Eigenvalues of the two branches near the start; default: the neutral eigenvalues of the
        plain flutter study at the start configuration (L the lower-frequency of the two
        lowest-speed crossings, ``zfold_mbs.bifurcation.seeds``).
    ftol : converged when max |F| <= ftol (units of omega_0).
    direct : DirectDescriptor, optional
        Reuse an evaluator (its reference is then used unless ``reference`` is given).

    Raises InputError when the branches cannot be named at the start, DoubleHopfError when Newton
    does not converge.
    """
    from zfold_mbs.bifurcation.seeds import labelled_neutral

    x0 = np.asarray(HIGH_ANGLE_START if start is None else start, dtype=float)
    if x0.shape != (3,) or not np.all(np.isfinite(x0)):
        raise InputError(f"start: expected (offset, fold [rad], vstar), got {start!r}")
    if direct is None or reference is not None:
        if reference is None:
            got = labelled_neutral(card, float(x0[0]), math.degrees(x0[1]))
            if got is None:
                raise InputError(f"start: L and H do not both cross at offset {x0[0]:g}, "
                                 f"fold {math.degrees(x0[1]):g} deg")
            reference = {b: got[b][1] for b in BRANCHES}
        if direct is None:
            direct = DirectDescriptor(card, reference)
        else:
            direct.reference = dict(reference)
    res = newton_scaled(direct.conditions, x0, jac=direct.jacobian, scale=np.array(BOX_WIDTHS),
                        ftol=ftol, xtol=1e-9, max_iter=max_iter)
    if not res.converged:
        raise DoubleHopfError(f"resonant point: Newton did not converge from {x0.tolist()} "
                         f"(|F| = {res.residual:.3g} after {res.iterations} iterations)")
    pairs = direct.pairs(res.x)
    return point_from_pairs(direct, res.x, pairs, res.iterations)
