"""The direct coupled descriptor as a function of (eps_A, phi, V*) (paper Eq. 20-21, 26, 38).

At every configuration mu = (eps_A, phi) the card is linearized afresh
(``zfold_mbs.coupling.primitives.coupled_model``: structure, attachment,
UVLM and the configuration's own balanced reduced wake), exactly what
``zfold flutter --offset --fold`` analyses. This is the reference against
which the local chart of ``zfold_mbs.bifurcation.local_chart`` is measured,
and the model in which the resonant point is re-evaluated (Table 4).

Unknowns x = (eps_A, phi [rad], V*), V* = U / (b omega_0). Eigenvalues are
gauge invariant, so the per-configuration wake basis does not matter for
them; its eigenvectors are in that configuration's wake coordinates.

The L and H pairs are followed by nearest eigenvalue (``pairs``): each call
updates the reference to the pairs just found when they moved by less than
``FOLLOW_TOL`` omega_0 (``pairs.follows``), so successive evaluations at nearby
points (Newton, finite differences) stay on the same branches and a wild
trial point does not carry the reference away.
Configurations are cached (the last few), so the finite-difference columns
in V* reuse one linearization.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from typing import Mapping

import numpy as np

from analyses.continuation import fd_jacobian
from analyses.descriptor import assemble
from zfold_mbs.bifurcation.pairs import BRANCHES, CriticalPairs, critical_pairs, follows
from zfold_mbs.card import Card
from zfold_mbs.coupling.primitives import CoupledModel, coupled_model
from zfold_mbs.errors import InputError

__all__ = ["DirectDescriptor", "PARAMETER_NAMES"]

PARAMETER_NAMES = ("offset", "fold", "vstar")


class DirectDescriptor:
    """(eps_A, phi [rad], V*) -> L/H pairs of the configuration's coupled reduced descriptor.

    Parameters
    ----------
    card : Card
        Model card (grids, orders, reference frequency); its configuration is replaced.
    reference : {'L': lam_L, 'H': lam_H} [1/s]
        Eigenvalues of the two branches near the first point evaluated.
    cache_size : int
        Linearized configurations kept.
    """

    def __init__(self, card: Card, reference: Mapping[str, complex], cache_size: int = 8):
        if card.model.omega0 is None:
            raise InputError("model.reference_frequency_hz: the double-Hopf analysis needs omega0")
        self.card = card
        self.omega0 = float(card.model.omega0)
        self.semichord = 0.5 * card.components[0].chord
        self.reference = {b: complex(reference[b]) for b in BRANCHES}
        self._models: OrderedDict = OrderedDict()
        self._size = int(cache_size)
        self.evaluations = 0

    def speed(self, vstar: float) -> float:
        """U = V* b omega_0 [m/s]."""
        return float(vstar) * self.semichord * self.omega0

    def model(self, offset: float, fold: float) -> CoupledModel:
        """The linearized configuration (eps_A, phi [rad]), cached."""
        key = (round(float(offset), 13), round(float(fold), 13))
        if key not in self._models:
            conf = self.card.with_configuration(offset=float(offset), fold_deg=math.degrees(float(fold)))
            self._models[key] = coupled_model(conf)
            self.evaluations += 1
            while len(self._models) > self._size:
                self._models.popitem(last=False)
        self._models.move_to_end(key)
        return self._models[key]

    def pairs(self, x, *, update: bool = True) -> CriticalPairs:
        """L and H pairs at x = (eps_A, phi [rad], V*); updates the reference unless ``update=False``."""
        e, f, v = (float(t) for t in np.asarray(x, dtype=float))
        cm = self.model(e, f)
        pen = assemble(cm.reduced, self.speed(v))
        got = critical_pairs(pen.E, pen.L, self.reference, self.omega0)
        if update and follows(self.reference, got.eigenvalues, self.omega0):
            self.reference = dict(got.eigenvalues)
        return got

    def conditions(self, x) -> np.ndarray:
        """Eq. (38) F(x) = [beta_L, beta_H, omega_H - 2 omega_L] / omega_0, (3,)."""
        return self.pairs(x).conditions

    def neutrality(self, x) -> np.ndarray:
        """[beta_L, beta_H] / omega_0 at x, (2,) (the curves of Eq. 38, first two conditions)."""
        return self.conditions(x)[:2]

    def jacobian(self, x, typical=(0.05, math.radians(2.5), 0.05)) -> np.ndarray:
        """Central-difference dF/dx (3, 3), columns (eps_A, phi [rad], V*) (``analyses.continuation``)."""
        x = np.asarray(x, dtype=float)
        ref = dict(self.reference)
        J = fd_jacobian(self.conditions, x, typical)
        self.reference = ref
        return J
