"""Fold hinges: revolute joints with linear + cubic torsional springs, and the
``frequency_ratio`` stiffness rule.

A hinge joins the tip node of component k to the root node of component k+1
(coincident points). The joint is an ``ObjectJointGeneric`` that locks the
three relative translations and the two relative rotations normal to the
chordwise hinge axis (``constrainedAxes = [1,1,1,1,0,1]``, the joint frame's y
axis is the hinge axis). The spring is an ``ObjectConnectorTorsionalSpringDamper``
whose marker z axes are the hinge axis (+e_x), so its rotation is the hinge
angle theta: the deviation of component k+1 from the reference fold, positive
lifting the outboard part. It is torque-free at theta = 0 (the reference fold
is built into the geometry). The hinge torque is

    tau(theta) = -(k theta + beta kbar3 theta^3)

with ``beta`` a run parameter (``Structure.parameters["beta"]``, default 1).

Stiffness rule (card key ``frequency_ratio`` r_J): k = (r_J omega_0)^2 J with
J the mass moment of inertia about the hinge axis of everything outboard of the
hinge at phi = 0, computed from the card (continuous, grid independent):
J = sum_j [ m_j ((a_j + L_j)^3 - a_j^3) / 3 + ROTARY_FLOOR I_p,j L_j ], a_j the
distance from the hinge to the root of component j. The cg offset is chordwise,
i.e. parallel to the hinge axis, so it does not change the distance to the
axis; the polar inertia acts about the spanwise axis and enters only through
the section's chordwise-axis rotary inertia (ROTARY_FLOOR I_p, see beams.py).
"""
from __future__ import annotations

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii

from zfold_mbs.structure.beams import ROTARY_FLOOR
from zfold_mbs.card import Card

__all__ = ["hinge_inertia", "hinge_stiffnesses", "add_hinge"]

#: global joint frame, columns (-e_y, e_x, e_z): its free y axis is the hinge axis e_x
_JOINT_FRAME = np.column_stack([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
#: global spring frame, columns (e_y, e_z, e_x): its z axis is the hinge axis e_x
_SPRING_FRAME = np.column_stack([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def hinge_inertia(card: Card, hinge: int) -> float:
    """Inertia J [kg m^2] about hinge ``hinge`` (0-based) of all outboard mass at phi = 0."""
    J = 0.0
    a = 0.0
    for comp in card.components[hinge + 1 :]:
        m, L = comp.mass_per_length, comp.length
        J += m * ((a + L) ** 3 - a**3) / 3.0 + ROTARY_FLOOR * comp.polar_inertia * L
        a += L
    return J


def hinge_stiffnesses(card: Card) -> np.ndarray:
    """Linear hinge stiffnesses k [N m/rad], shape (n_hinges,): card value or the frequency_ratio rule."""
    out = []
    for i, h in enumerate(card.hinges):
        if h.stiffness is not None:
            out.append(h.stiffness)
        else:
            out.append((h.frequency_ratio * card.model.omega0) ** 2 * hinge_inertia(card, i))
    return np.array(out, dtype=float)


def add_hinge(
    mbs: exu.MainSystem,
    node_a: int,
    node_b: int,
    frame_a: np.ndarray,
    frame_b: np.ndarray,
    stiffness: float,
    cubic_stiffness: float,
    parameters: dict,
) -> tuple[int, int]:
    """Add joint and spring between node_a (tip of k) and node_b (root of k+1).

    Parameters
    ----------
    frame_a, frame_b : (3, 3)
        Reference Exudyn node frames of the two nodes (global columns).
    stiffness, cubic_stiffness : float
        k [N m/rad], kbar3 [N m/rad^3].
    parameters : dict
        Mutable run parameters; ``parameters["beta"]`` scales the cubic term.

    Returns
    -------
    (joint, spring) Exudyn object numbers.
    """
    # marker frames: frame_a @ A = frame_b @ B = the global joint (spring) frame, so the two
    # frames coincide in the reference configuration (hinge axes are e_x at every fold angle)
    def marker(node, frame, target):
        return mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=node, localHT=exu.HT(rotation=frame.T @ target)))

    joint = mbs.AddObject(
        eii.ObjectJointGeneric(
            markerNumbers=[marker(node_a, frame_a, _JOINT_FRAME), marker(node_b, frame_b, _JOINT_FRAME)],
            constrainedAxes=[1, 1, 1, 1, 0, 1],
        )
    )
    kwargs = {}
    if cubic_stiffness != 0.0:
        def torque(mbs_, t, item, rotation, omega, k, d, offset):
            theta = rotation - offset
            return k * theta + d * omega + parameters["beta"] * cubic_stiffness * theta**3

        kwargs["springTorqueUserFunction"] = torque
    spring = mbs.AddObject(
        eii.ObjectConnectorTorsionalSpringDamper(
            markerNumbers=[marker(node_a, frame_a, _SPRING_FRAME), marker(node_b, frame_b, _SPRING_FRAME)],
            stiffness=stiffness,
            damping=0.0,
            **kwargs,
        )
    )
    return joint, spring

