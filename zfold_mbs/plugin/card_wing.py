"""A model card's wing described through the plugin API (paper Eq. 1, 12, 17).

The card's Exudyn structure (``zfold_mbs.structure.builder``) is one more user
``MainSystem``: component k is a flat surface from its root leading edge along
R_x(Phi_k) e_y (``zfold_mbs.coupling.geometry``), carried by the nodes of its
beam stations, its attachment axis on the structural axis x_S = (0.25 - eps_A) c
(Eq. 17). :func:`card_surfaces` writes exactly that as ``SurfaceAttachment``s,
so ``attach_surfaces`` + ``linear_model`` with the card's basis Phi reproduce
the card path (``zfold_mbs.coupling.primitives.coupled_model``); the tests
check it primitive by primitive.
"""
from __future__ import annotations

from zfold_mbs.coupling.geometry import component_surfaces
from zfold_mbs.plugin.surface import LiftingSurface, SurfaceAttachment, node

__all__ = ["card_surfaces"]


def card_surfaces(structure, chord_panels: int | None = None,
                  span_panels: int | None = None) -> tuple[SurfaceAttachment, ...]:
    """One SurfaceAttachment per component of ``structure.card`` (module docstring).

    Parameters
    ----------
    structure : zfold_mbs.structure.builder.Structure   (either node flavour)
    chord_panels, span_panels : panels per component (default the card's grid)
    """
    card = structure.card
    nu = card.grid.chord_panels if chord_panels is None else int(chord_panels)
    nv = card.grid.span_panels_per_component if span_panels is None else int(span_panels)
    frac = structure.geometry.axis_chord_fraction
    out = []
    for surf in component_surfaces(card):
        own = structure.geometry.stations(surf.index)
        s = LiftingSurface(root_leading_edge=tuple(surf.root), span=tuple(surf.length * surf.span_direction),
                           chord=surf.chord, chord_panels=nu, span_panels=nv,
                           name=f"component[{surf.index + 1}]")
        out.append(SurfaceAttachment(s, carriers=tuple(node(int(structure.nodes[i])) for i in own),
                                     axis_chord_fraction=frac))
    return tuple(out)
