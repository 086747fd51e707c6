"""Lifting surfaces of a user's own Exudyn model: planform, panels and carriers (paper Eq. 1, 12, 17).

A :class:`LiftingSurface` is a flat, constant-chord strip in the user's global
frame. Its material chart (Eq. 12) is

    X(u, v) = r_LE + u c e_c + eta(v) s,

``u`` in [0, 1] leading -> trailing edge along the unit chord direction
``e_c``, ``v`` in [0, 1] root -> tip, ``s`` the root-to-tip leading-edge vector
[m] (a sweep is a component of ``s`` along ``e_c``) and ``eta(v)`` the physical
span fraction of the panel spacing (``"uniform"``: eta = v; ``"tip"``: eta =
sin(pi v / 2), panels clustered at the tip, the natural choice for a mirrored
half wing; ``"cosine"``: eta = (1 - cos(pi v)) / 2, clustered at both ends).
The panel normal is Eq. (1), n = e_c x s / |e_c x s|: with e_c = +x and s along
+y it is +z.

Section frame. Every point of the surface moves with a *section frame*
(columns e_x = e_c chordwise aft, e_y = n x e_c in the plane towards the tip,
e_z = n), the frame of ``zfold_mbs.plugin.stations``. The attachment axis
is the straight line u = x_a / c of the surface (x_a the chordwise position of
the axis aft of the leading edge, Eq. 17's x_S): a section point xi aft of it
sits at X = r(eta) + xi R(eta) e_x (Eq. 66).

Carriers (:class:`Carrier`). The surface is carried by two or more structural
points of the user's ``MainSystem``: rigid nodes (a rigid body's node, the
nodes of a geometrically exact beam), rigid node markers, or rigid-body
markers with a local position. Carrier ``i`` carries the axis point at span
fraction eta_i (default: the projection of its reference position on the span
vector); between two carriers the section pose is interpolated exactly as on a
card wing, r = (1 - alpha) r_a + alpha r_b, R = R_a exp(alpha log(R_a^T R_b)).
Two carriers on one rigid body make the surface move rigidly with it; one
carrier per beam node makes it follow the beam. A surface that overhangs its
first or last carrier is extrapolated rigidly from the nearest pair.

Not modelled: taper, twist, camber (the surface is flat and of constant chord);
surfaces are separate lattices joined only through their influence.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from aero.lattice import Chart
from zfold_mbs.errors import InputError

__all__ = ["Carrier", "LiftingSurface", "SPACINGS", "SurfaceAttachment", "body", "marker", "node"]

SPACINGS = ("uniform", "tip", "cosine")


def _vector(name: str, value) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise InputError(f"{name}: must be a finite 3-vector, got {value!r}")
    return a


@dataclass(frozen=True)
class LiftingSurface:
    """A flat, constant-chord lifting surface (module docstring).

    Parameters
    ----------
    root_leading_edge : (3,) [m]   leading edge at the root (u = v = 0), global frame
    span : (3,) [m]                root-to-tip leading-edge vector (its length is the span)
    chord : float [m]              > 0
    chord_panels, span_panels : int   panels along u and v, >= 1
    chord_direction : (3,)         leading -> trailing edge direction (normalized), default +x
    span_spacing : str             "uniform", "tip" or "cosine" (module docstring)
    name : str                     label for messages
    """

    root_leading_edge: tuple
    span: tuple
    chord: float
    chord_panels: int
    span_panels: int
    chord_direction: tuple = (1.0, 0.0, 0.0)
    span_spacing: str = "uniform"
    name: str = "surface"

    def __post_init__(self):
        for key in ("root_leading_edge", "span", "chord_direction"):
            object.__setattr__(self, key, tuple(_vector(f"{self.name}.{key}", getattr(self, key))))
        if not (np.isfinite(self.chord) and self.chord > 0):
            raise InputError(f"{self.name}.chord: must be > 0 m, got {self.chord!r}")
        for key in ("chord_panels", "span_panels"):
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"{self.name}.{key}: must be an integer >= 1, got {v!r}")
        if self.span_spacing not in SPACINGS:
            raise InputError(f"{self.name}.span_spacing: must be one of {SPACINGS}, got {self.span_spacing!r}")
        e = np.asarray(self.chord_direction)
        if np.linalg.norm(e) == 0:
            raise InputError(f"{self.name}.chord_direction: must be non-zero")
        if np.linalg.norm(np.cross(e, np.asarray(self.span))) <= 1e-9 * np.linalg.norm(self.span):
            raise InputError(f"{self.name}.span: must be non-zero and not parallel to chord_direction")

    @cached_property
    def frame(self) -> np.ndarray:
        """(3, 3) section frame, columns (e_x chordwise aft, e_y towards the tip, e_z normal)."""
        ex = np.asarray(self.chord_direction) / np.linalg.norm(self.chord_direction)
        ez = np.cross(ex, self.span)
        ez = ez / np.linalg.norm(ez)
        F = np.stack([ex, np.cross(ez, ex), ez], axis=1)
        F.setflags(write=False)          # cached: shared by every use of the surface
        return F

    @property
    def span_length(self) -> float:
        """|s| [m]."""
        return float(np.linalg.norm(self.span))

    @property
    def area(self) -> float:
        """Planform area c |e_c x s| [m^2] (one side, no mirror image)."""
        return float(self.chord * np.linalg.norm(np.cross(self.frame[:, 0], self.span)))

    def eta(self, v: np.ndarray) -> np.ndarray:
        """Physical span fraction eta(v) of the panel spacing (module docstring)."""
        v = np.asarray(v, dtype=float)
        if self.span_spacing == "tip":
            return np.sin(0.5 * np.pi * v)
        if self.span_spacing == "cosine":
            return 0.5 * (1.0 - np.cos(np.pi * v))
        return v

    @property
    def chart(self) -> Chart:
        """Material chart X(u, v) -> (..., 3) [m] (Eq. 12)."""
        r0, ex, s, c = np.asarray(self.root_leading_edge), self.frame[:, 0], np.asarray(self.span), self.chord

        def chart(u, v):
            u = np.asarray(u, dtype=float)[..., None]
            return r0 + u * (c * ex) + self.eta(v)[..., None] * s

        return chart

    def axis_point(self, eta: np.ndarray, axis_x: float) -> np.ndarray:
        """Points (..., 3) [m] of the attachment axis u = axis_x / c at span fractions eta."""
        eta = np.asarray(eta, dtype=float)[..., None]
        return np.asarray(self.root_leading_edge) + axis_x * self.frame[:, 0] + eta * np.asarray(self.span)

    def span_fraction(self, points: np.ndarray) -> np.ndarray:
        """Span fraction eta of points (..., 3) [m]: their projection on the span direction e_y."""
        ey = self.frame[:, 1]
        d = np.asarray(points, dtype=float) - np.asarray(self.root_leading_edge)
        return d @ ey / float(np.dot(self.span, ey))

    def chord_position(self, point: np.ndarray) -> float:
        """Chordwise position [m] of a point aft of the leading-edge line (along e_x)."""
        p = np.asarray(point, dtype=float) - np.asarray(self.root_leading_edge)
        eta = self.span_fraction(point)
        return float((p - eta * np.asarray(self.span)) @ self.frame[:, 0])


@dataclass(frozen=True)
class Carrier:
    """A structural point of the user's MainSystem that carries a surface.

    kind : "node" (a rigid node number), "marker" (a ``MarkerNodeRigid`` or a
    ``MarkerBodyRigid`` on an ``ObjectRigidBody``) or "body" (an ``ObjectRigidBody``,
    with ``local_position`` [m] in its body frame).
    eta : span fraction carried, or None for the projection of the carrier's
    reference position on the span vector.
    """

    kind: str
    number: int
    local_position: tuple = (0.0, 0.0, 0.0)
    eta: float | None = None

    def __post_init__(self):
        if self.kind not in ("node", "marker", "body"):
            raise InputError(f"carrier kind: must be 'node', 'marker' or 'body', got {self.kind!r}")
        try:  # Exudyn item indices (NodeIndex, ObjectIndex, MarkerIndex) convert by int()
            number = int(self.number)
        except (TypeError, ValueError):
            number = -1
        if isinstance(self.number, (bool, float)) or number < 0:
            raise InputError(f"carrier {self.kind}: number must be an integer >= 0, got {self.number!r}")
        object.__setattr__(self, "number", number)
        object.__setattr__(self, "local_position", tuple(_vector("carrier local_position", self.local_position)))
        if self.eta is not None and not np.isfinite(self.eta):
            raise InputError(f"carrier eta: must be finite, got {self.eta!r}")


def node(number: int, eta: float | None = None) -> Carrier:
    """Carrier: rigid node ``number`` of the MainSystem."""
    return Carrier("node", number, eta=eta)


def marker(number: int, eta: float | None = None) -> Carrier:
    """Carrier: rigid marker ``number`` (MarkerNodeRigid, or MarkerBodyRigid on a rigid body)."""
    return Carrier("marker", number, eta=eta)


def body(number: int, local_position=(0.0, 0.0, 0.0), eta: float | None = None) -> Carrier:
    """Carrier: the point ``local_position`` [m] (body frame) of ``ObjectRigidBody`` ``number``."""
    return Carrier("body", number, local_position=local_position, eta=eta)


@dataclass(frozen=True)
class SurfaceAttachment:
    """Which structural points carry a surface, and where its attachment axis runs.

    Parameters
    ----------
    surface : LiftingSurface
    carriers : sequence of Carrier (or int: a rigid node number), root to tip, >= 2,
        strictly increasing span fractions
    axis_chord_fraction : float or None
        x_a / c of the attachment axis (module docstring); default: the chordwise
        position of the first carrier's reference point.
    """

    surface: LiftingSurface
    carriers: tuple
    axis_chord_fraction: float | None = None

    def __post_init__(self):
        if not isinstance(self.surface, LiftingSurface):
            raise InputError(f"surface: must be a LiftingSurface, got {type(self.surface).__name__}")
        cs = tuple(c if isinstance(c, Carrier) else node(c) for c in self.carriers)
        if len(cs) < 2:
            raise InputError(f"{self.surface.name}.carriers: need at least 2 carriers (root and tip), got {len(cs)}")
        object.__setattr__(self, "carriers", cs)
        if self.axis_chord_fraction is not None and not np.isfinite(self.axis_chord_fraction):
            raise InputError(f"{self.surface.name}.axis_chord_fraction: must be finite")
