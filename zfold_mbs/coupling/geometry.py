"""Undeformed aerodynamic surfaces of a model card (Eq. 1, 12; docs/conventions.md).

Component ``k`` (0-based, root to tip) is a flat rectangle of its length and
chord, leading edge at ``x = 0``, spanning along ``R_x(Phi_k) e_y`` with the
accumulated fold ``Phi_k = sum_{j<k} fold_sign_j phi`` (hinge ``j`` joins
component ``j`` and ``j+1``; positive lifts the outboard part). Its material
chart (Eq. 12) is

``X_k(u, v) = r_k + u c_k e_x + v L_k R_x(Phi_k) e_y``,

``u`` leading -> trailing edge, ``v`` root -> tip, so the normal of Eq. (1)
is ``R_x(Phi_k) e_z``. Adjacent components share their joint edge (equal
chords). The lattice is mirrored about ``y = 0`` when ``air.symmetry_plane``.
The structural-axis offset eps_A does not move the surface (conventions).
Pure numpy: no Exudyn import, so the aero command stays light.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero.lattice import Chart, Lattice, Surface, build_lattice, flat_chart
from zfold_mbs.card import Card
from zfold_mbs.rotations import rotation_x

__all__ = ["ComponentSurface", "component_surfaces", "undeformed_lattice"]


@dataclass(frozen=True)
class ComponentSurface:
    """Undeformed surface of one component.

    Attributes
    ----------
    index : int             component index, 0-based, root to tip
    root : (3,) array [m]   leading edge at the component root
    fold_angle : float [rad]  accumulated fold Phi_k
    length, chord : float [m]
    """

    index: int
    root: np.ndarray
    fold_angle: float
    length: float
    chord: float

    @property
    def span_direction(self) -> np.ndarray:
        """Unit root -> tip direction ``R_x(Phi_k) e_y``."""
        return rotation_x(self.fold_angle)[:, 1]

    @property
    def chart(self) -> Chart:
        """Material chart ``X(u, v) -> (..., 3)`` [m] (module docstring)."""
        return flat_chart(self.root, self.length * self.span_direction, self.chord)


def component_surfaces(card: Card, fold: float | None = None) -> tuple[ComponentSurface, ...]:
    """Undeformed component surfaces of ``card``.

    Parameters
    ----------
    card : Card
    fold : float [rad], optional
        Fold angle phi; default the card's configuration.
    """
    phi = card.configuration.fold if fold is None else float(fold)
    out, root, angle = [], np.zeros(3), 0.0
    signs = [0] + [h.fold_sign for h in card.hinges]
    for k, comp in enumerate(card.components):
        angle = angle + signs[k] * phi if k > 0 else 0.0
        out.append(ComponentSurface(index=k, root=root.copy(), fold_angle=angle,
                                    length=comp.length, chord=comp.chord))
        root = root + comp.length * rotation_x(angle)[:, 1]
    return tuple(out)


def undeformed_lattice(card: Card, fold: float | None = None) -> Lattice:
    """Vortex-ring lattice of the undeformed card geometry (grid and symmetry from the card)."""
    g = card.grid
    surfaces = [Surface(s.chart, g.chord_panels, g.span_panels_per_component, name=f"component[{s.index + 1}]")
                for s in component_surfaces(card, fold)]
    return build_lattice(surfaces, mirror=card.air.symmetry_plane)
