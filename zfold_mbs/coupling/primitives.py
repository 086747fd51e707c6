"""Card -> coupled aeroelastic primitives (paper Eq. 13, 16, 19-21, 26, 35).

One configuration (offset eps_A, fold phi) of a model card becomes:

1. the reduced structural model (``zfold_mbs.structure.basis``: M_s, C_s, K_s, Eq. 23, 27);
2. the attached lattice and its linear maps N_q1, N_v, P_out
   (``zfold_mbs.coupling.attachment``, Eq. 13, 16-17);
3. the speed-free linear UVLM of that (folded, undeformed) lattice
   (``aero.linear``: A1, B1, C1, D1, Ddot1 from control-point normal velocity
   to panel normal force, Eq. 19, 75);
4. the primitive set P of ``analyses.descriptor`` with the aerodynamic output
   pulled back to generalized forces: C1 <- P_out C1, D1 <- P_out D1,
   Ddot1 <- P_out Ddot1 (Eq. 16, 18b).

Full order keeps every transported-wake state. The reduced variant projects
only the strictly proper wake part (Eq. 26, 35) with a balanced basis computed
on the *structural* ports, as the paper does: input u_n = U (Nq1 + i k Nv / b) q
for reduced frequency k = omega b / U, so the input columns [Nq1, Nv / b] weigh
displacement- and rate-driven normal wash alike at k ~ 1; the output is the
generalized force P_out f. Direct and pressure-rate blocks stay in natural
coordinates. The structural order r_s is set by the card (``[reduction]
structural_order``); hinge coordinates are always kept.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from aero.linear import LinearUVLM, WakeSettings, build_linear
from aero.gramians import SparsePlusLowRank
from aero.reduction import BalancedWake, balanced_truncation
from analyses.descriptor import Primitives, project_wake
from analyses.structured import StructuredGenerator
from zfold_mbs.coupling.attachment import AttachedLattice, attach
from zfold_mbs.structure.basis import StructuralModel, structural_model
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError

__all__ = ["CoupledModel", "coupled_model", "wake_settings"]


def wake_settings(card: Card) -> WakeSettings:
    """Transported wake rows and row length [m] from ``[grid]`` (spacing in chords)."""
    chord = card.components[0].chord
    return WakeSettings.from_chords(card.grid.wake_rows, card.grid.wake_spacing, chord)


@dataclass(frozen=True, eq=False)
class CoupledModel:
    """Everything the linear analysis of one configuration needs.

    Attributes
    ----------
    card : Card
    structure : StructuralModel
    attached : AttachedLattice
    aero : LinearUVLM                 panel-level speed-free blocks
    full : Primitives                 full-order wake, generalized ports
    reduced : Primitives or None      wake projected to r_w (Eq. 35), None if not requested
    wake_basis : BalancedWake or None
    semichord : float                 b = c / 2 [m]
    wake_generator : StructuredGenerator   structured A1, B1 of ``full`` (property)
    """

    card: Card
    structure: StructuralModel
    attached: AttachedLattice
    aero: LinearUVLM
    full: Primitives
    reduced: Primitives | None
    wake_basis: BalancedWake | None
    semichord: float

    @cached_property
    def wake_generator(self) -> StructuredGenerator:
        """Structured form of the full-order wake blocks of :attr:`full`.

        A1 = S1 + L R (sparse row transport + rank-S shed-row feedback) and
        B1 = L_in R_in (only the first wake row is driven), from
        ``aero.linear.LinearUVLM``; pass it to ``TargetedSolver`` /
        ``track_branches(..., generator=...)`` for the full-order wake.
        """
        S1, L, R = self.aero.wake_generator_factors()
        return StructuredGenerator(S1, L, R, self.aero.input_left, self.aero.input_right)

    def primitives(self, full_order: bool = False) -> Primitives:
        """The primitive set for the analysis: full-order wake or reduced."""
        if full_order or self.reduced is None:
            return self.full
        return self.reduced

    @property
    def omega0(self) -> float | None:
        """Reference circular frequency [rad/s] or None."""
        return self.card.model.omega0

    def vstar(self, speed: float | None) -> float | None:
        """V* = U / (b omega_0) (nomenclature), None without reference frequency."""
        w0 = self.omega0
        return None if (speed is None or w0 is None) else float(speed) / (self.semichord * w0)


def _partitions(sm: StructuralModel) -> dict[str, np.ndarray]:
    return {name: np.asarray(idx, dtype=int) for name, idx in sm.block_indices.items()}


def coupled_model(card: Card, *, reduce: bool = True, wake_order: int | None = None,
                  n_elements: int | None = None, span_panels: int | None = None,
                  structure: StructuralModel | None = None) -> CoupledModel:
    """Build structure, attachment, linear UVLM and the primitive sets of one configuration.

    Parameters
    ----------
    card : Card
        Configuration from ``card.configuration`` (use ``card.with_configuration``).
    reduce : bool
        Also build the balanced reduced-wake primitives (order ``wake_order`` or the card's
        ``[reduction] wake_order``).
    n_elements, span_panels : int, optional
        Override the card's beam elements and spanwise panels per component.
    structure : StructuralModel, optional
        Reuse an already built structural model (must match the card and grid).
    """
    sm = structure if structure is not None else structural_model(card, n_elements=n_elements)
    att = attach(sm, span_panels=span_panels)
    lin = build_linear(att.lattice, wake_settings(card), density=card.air.density, keep_operators=False)
    P_out = att.P_out
    full = Primitives(A1=lin.A1, B1=lin.B1, C1=P_out @ lin.C1, D1=P_out @ lin.D1,
                      Ddot1=P_out @ lin.Ddot1, Nq1=att.N_q1, Nv=att.N_v,
                      Ms=sm.M_s, Cs=sm.C_s, Ks=sm.K_s, partitions=_partitions(sm))
    semichord = 0.5 * card.components[0].chord
    reduced, basis = None, None
    r_w = card.reduction.wake_order if wake_order is None else wake_order
    if reduce and r_w is not None:
        if r_w < 1:
            raise InputError(f"reduction.wake_order: must be >= 1, got {r_w}")
        b_in = lin.B1 @ np.hstack([att.N_q1, att.N_v / semichord])
        a1 = SparsePlusLowRank(*lin.wake_generator_factors())
        basis = balanced_truncation(a1, b_in, full.C1, int(r_w))
        reduced = project_wake(full, basis.V, basis.W)
    return CoupledModel(card=card, structure=sm, attached=att, aero=lin, full=full, reduced=reduced,
                        wake_basis=basis, semichord=semichord)
