"""Attach lifting surfaces to nodes and markers of a user's ``MainSystem`` (paper Eq. 12, 16-17, 66).

:func:`attach_surfaces` resolves every carrier of every
:class:`~zfold_mbs.plugin.surface.SurfaceAttachment` to a rigid Exudyn node
``n`` and builds one *station* per carrier: the attachment-axis point p_i and
the surface's section frame F (``LiftingSurface.frame``), both rigidly fixed
to the node at the reference (Exudyn ``Initial``) configuration:

    d_i = R_n0^T (p_i - r_n0)      offset in the node frame [m]
    C_i = R_n0^T F                 section axes in the node frame

(an axis point closer to its node than 1e-12 times the larger of chord and
span is taken to be at the node, d_i = 0: the nodes of a beam on the
attachment axis, as on a card wing), so at any state the station pose is
r_i = r_n + R_n d_i, R_i = R_n C_i, its velocity v_i = v_n + omega_n x (R_n d_i) and its angular velocity omega_n
(global frame, from ``GetNodeOutput``). The aerodynamic stations (panel
corners, ring vertices, control points, force points) are then placed between
stations by the very ``StationMap`` objects of the card wing
(``zfold_mbs.plugin.stations``), with the span fraction eta in place of
the beam arc length.

Load pullback (Eq. 16-17, 70). The force element returns a force F_i and a
moment M_i per station (``zfold_mbs.plugin.force_element.pullback``, the
exact transpose of the interpolation); a station passes them to its node as

    F_n += F_i,    M_n += M_i + (R_n d_i) x F_i,

the transpose of r_i = r_n + R_n d_i, and Exudyn's ``LoadForceVector`` /
``LoadTorqueVector`` on a ``MarkerNodeRigid`` return them to the node
coordinates by virtual work. Resultant force and moment are preserved exactly.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

import exudyn as exu

from aero.lattice import Lattice, StationPositions, Stations, lattice_from_stations, station_coordinates
from zfold_mbs.plugin.stations import place_stations, station_map
from zfold_mbs.errors import InputError
from zfold_mbs.plugin.surface import Carrier, SurfaceAttachment

__all__ = ["Attachment", "NodeStates", "attach_surfaces", "node_states", "station_states"]

_KEYS = ("corners", "vertices", "collocation", "force_points")
_OUT = exu.OutputVariableType


def _node_pose(mbs, n: int, configuration) -> tuple[np.ndarray, np.ndarray]:
    kind = mbs.GetNode(n)["nodeType"]
    if not kind.startswith("RigidBody") or kind == "RigidBody2D":
        raise InputError(f"carrier node {n}: type {kind!r} is not a rigid (position and rotation) 3-D node")
    try:
        r = np.asarray(mbs.GetNodeOutput(n, _OUT.Position, configuration=configuration), dtype=float)
        R = np.asarray(mbs.GetNodeOutput(n, _OUT.RotationMatrix, configuration=configuration),
                       dtype=float).reshape(3, 3)
    except Exception as exc:  # noqa: BLE001 - Exudyn raises plain RuntimeErrors
        raise InputError(f"carrier node {n}: not a rigid (position and rotation) node of this MainSystem "
                         f"({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") from None
    return r, R


def _resolve(mbs, c: Carrier) -> tuple[int, np.ndarray]:
    """(rigid node number, carrier point in the node frame [m]) of a carrier."""
    if c.kind == "node":
        if c.number >= mbs.systemData.NumberOfNodes():
            raise InputError(f"carrier node {c.number}: the MainSystem has {mbs.systemData.NumberOfNodes()} nodes")
        return c.number, np.zeros(3)
    if c.kind == "marker":
        if c.number >= mbs.systemData.NumberOfMarkers():
            raise InputError(f"carrier marker {c.number}: the MainSystem has {mbs.systemData.NumberOfMarkers()} markers")
        mk = mbs.GetMarker(c.number)
        if mk["markerType"] == "NodeRigid":
            return int(mk["nodeNumber"]), np.zeros(3)
        if mk["markerType"] == "BodyRigid":
            return _resolve(mbs, Carrier("body", int(mk["bodyNumber"]), tuple(mk["localPosition"])))
        raise InputError(f"carrier marker {c.number}: type {mk['markerType']!r} is not supported "
                         "(use MarkerNodeRigid or MarkerBodyRigid on an ObjectRigidBody)")
    if c.number >= mbs.systemData.NumberOfObjects():
        raise InputError(f"carrier body {c.number}: the MainSystem has {mbs.systemData.NumberOfObjects()} objects")
    ob = mbs.GetObject(c.number)
    if ob["objectType"] != "RigidBody":
        raise InputError(f"carrier body {c.number}: type {ob['objectType']!r} is not an ObjectRigidBody "
                         "(attach beams by their nodes)")
    return int(ob["nodeNumber"]), np.asarray(c.local_position, dtype=float)


@dataclass(frozen=True, eq=False)
class Attachment:
    """Surfaces attached to a MainSystem (module docstring). Build with :func:`attach_surfaces`.

    Attributes
    ----------
    surfaces : tuple[SurfaceAttachment]
    nodes : (n_n,) int              distinct Exudyn node numbers that carry surfaces
    station_node : (n,) int         index into ``nodes`` of every station
    station_surface : (n,) int      surface of every station
    offsets : (n, 3) [m]            d_i, station point in its node frame
    axes : (n, 3, 3)                C_i, section axes in the node frame
    r0 : (n, 3) [m]; R0 : (n, 3, 3) reference station poses (global)
    eta : (n,)                      span fraction carried by every station
    axis_x : (n_s,) [m]             attachment-axis chord position of every surface
    stations : tuple[aero.lattice.Stations]   material coordinates (u, eta) per surface
    maps : tuple[dict[str, StationMap]]       placement of every station set per surface
    mirror : bool                   image about y = 0
    lattice : Lattice               reference lattice
    """

    surfaces: tuple
    nodes: np.ndarray
    station_node: np.ndarray
    station_surface: np.ndarray
    offsets: np.ndarray
    axes: np.ndarray
    r0: np.ndarray
    R0: np.ndarray
    eta: np.ndarray
    axis_x: np.ndarray
    stations: tuple
    maps: tuple
    mirror: bool
    lattice: Lattice

    @property
    def n_stations(self) -> int:
        return int(self.station_node.size)

    @property
    def arms(self) -> np.ndarray:
        """(n, 3) [m] reference lever arms R_n0 d_i from the carrier node to the station (global)."""
        return np.einsum("nij,nkj,nk->ni", self.R0, self.axes, self.offsets)

    @property
    def reference_chord(self) -> float:
        """Chord of the first surface [m] (sets the semichord b of V* and of the wake scaling)."""
        return float(self.surfaces[0].surface.chord)

    def place(self, positions: np.ndarray, frames: np.ndarray) -> list[StationPositions]:
        """Station sets of every surface from station poses (n, 3), (n, 3, 3) (Eq. 12, 66)."""
        return place_stations(self.maps, positions, frames)

    def lattice_at(self, positions: np.ndarray, frames: np.ndarray) -> Lattice:
        """Deformed lattice from station poses."""
        return lattice_from_stations(self.place(positions, frames), mirror=self.mirror)

    @cached_property
    def one_per_node(self) -> bool:
        """Station i is carried by node i, one station per node (station and node arrays coincide)."""
        return bool(self.nodes.size == self.n_stations and np.array_equal(self.station_node, np.arange(self.n_stations)))

    @cached_property
    def on_nodes(self) -> bool:
        """Every station sits at its node's reference point (all offsets d_i zero)."""
        return not np.any(self.offsets)

    def to_nodes(self, frames_n: np.ndarray, forces: np.ndarray, moments: np.ndarray):
        """Station loads (n, 3) -> node loads (n_n, 3): F_n = sum F_i, M_n = sum M_i + (R_n d_i) x F_i.

        frames_n : (n_n, 3, 3) node rotation matrices at the load state.
        """
        if self.on_nodes:
            m = moments
        else:
            arm = np.einsum("nij,nj->ni", frames_n[self.station_node], self.offsets)
            m = moments + np.cross(arm, forces)
        if self.one_per_node:
            return np.array(forces, dtype=float), np.array(m, dtype=float)
        F = np.zeros((self.nodes.size, 3))
        M = np.zeros((self.nodes.size, 3))
        np.add.at(F, self.station_node, forces)
        np.add.at(M, self.station_node, m)
        return F, M


def attach_surfaces(mbs, surfaces, *, mirror: bool = False) -> Attachment:
    """Attach lifting surfaces to a user's MainSystem at its reference (Initial) configuration.

    Parameters
    ----------
    mbs : exudyn MainSystem
        The user's system; it is assembled here (``mbs.Assemble()``) to read node poses.
    surfaces : SurfaceAttachment or sequence of them
    mirror : bool
        The model is a half configuration symmetric about y = 0 (the aerodynamic image
        is added; every surface must lie in y >= 0).

    Returns
    -------
    Attachment
    """
    if isinstance(surfaces, SurfaceAttachment):
        surfaces = (surfaces,)
    surfaces = tuple(surfaces)
    if not surfaces:
        raise InputError("surfaces: need at least one SurfaceAttachment")
    for s in surfaces:
        if not isinstance(s, SurfaceAttachment):
            raise InputError(f"surfaces: items must be SurfaceAttachment, got {type(s).__name__}")
    mbs.Assemble()
    init = exu.ConfigurationType.Initial
    nodes: list[int] = []
    st_node, st_surf, offs, axes, r0s, R0s, etas, axis_xs, stations, maps = ([] for _ in range(10))
    for k, att in enumerate(surfaces):
        surf = att.surface
        F = surf.frame
        resolved = [_resolve(mbs, c) for c in att.carriers]
        poses = [_node_pose(mbs, n, init) for n, _ in resolved]
        points = np.array([r + R @ lp for (r, R), (_, lp) in zip(poses, resolved)])
        eta = np.array([surf.span_fraction(p) if c.eta is None else float(c.eta)
                        for c, p in zip(att.carriers, points)])
        if np.any(np.diff(eta) <= 1e-9):
            raise InputError(f"{surf.name}.carriers: span fractions must increase strictly root to tip, "
                             f"got {np.round(eta, 6).tolist()}")
        if att.axis_chord_fraction is None:
            axis_x = surf.chord_position(points[0])
        else:
            axis_x = float(att.axis_chord_fraction) * surf.chord
        p = surf.axis_point(eta, axis_x)
        own = []
        on_node = 1e-12 * max(surf.chord, surf.span_length)   # [m] a station this close to its node is on it
        for (n, _), (r, R), pi in zip(resolved, poses, p):
            if n not in nodes:
                nodes.append(n)
            own.append(len(st_node))
            st_node.append(nodes.index(n))
            st_surf.append(k)
            if np.linalg.norm(pi - r) <= on_node:
                pi = r
            offs.append(R.T @ (pi - r))
            axes.append(R.T @ F)
            r0s.append(pi)
            R0s.append(F)
        own = np.array(own)
        st = station_coordinates(k, surf.chord_panels, surf.span_panels)
        # material v -> physical span fraction eta(v): the maps interpolate in eta
        st = Stations(surface=k, **{key: np.stack([getattr(st, key)[0], surf.eta(getattr(st, key)[1])])
                                    for key in _KEYS})
        maps.append({key: station_map(getattr(st, key), own, eta, 1.0, surf.chord, axis_x) for key in _KEYS})
        stations.append(st)
        etas.append(eta)
        axis_xs.append(axis_x)
    r0, R0 = np.array(r0s), np.array(R0s)
    lattice = lattice_from_stations(place_stations(maps, r0, R0), mirror=bool(mirror))
    return Attachment(surfaces=surfaces, nodes=np.array(nodes, dtype=int), station_node=np.array(st_node),
                      station_surface=np.array(st_surf), offsets=np.array(offs), axes=np.array(axes),
                      r0=r0, R0=R0, eta=np.concatenate(etas), axis_x=np.array(axis_xs),
                      stations=tuple(stations), maps=tuple(maps), mirror=bool(mirror), lattice=lattice)


@dataclass(frozen=True)
class NodeStates:
    """Global states of the carrier nodes (n_n,): positions, rotation matrices, velocities,
    angular velocities and, if read, accelerations and angular accelerations."""

    positions: np.ndarray
    frames: np.ndarray
    velocities: np.ndarray
    omegas: np.ndarray
    accelerations: np.ndarray | None = None
    alphas: np.ndarray | None = None


def node_states(mbs, att: Attachment, configuration=exu.ConfigurationType.Current,
                accelerations: bool = False) -> NodeStates:
    """Read the carrier-node states from Exudyn (``GetNodeOutput``, global frame)."""
    out = {k: [] for k in ("p", "R", "v", "w", "a", "al")}
    for n in att.nodes:
        n = int(n)
        out["p"].append(mbs.GetNodeOutput(n, _OUT.Position, configuration=configuration))
        out["R"].append(np.asarray(mbs.GetNodeOutput(n, _OUT.RotationMatrix, configuration=configuration)).reshape(3, 3))
        out["v"].append(mbs.GetNodeOutput(n, _OUT.Velocity, configuration=configuration))
        out["w"].append(mbs.GetNodeOutput(n, _OUT.AngularVelocity, configuration=configuration))
        if accelerations:
            out["a"].append(mbs.GetNodeOutput(n, _OUT.Acceleration, configuration=configuration))
            out["al"].append(mbs.GetNodeOutput(n, _OUT.AngularAcceleration, configuration=configuration))
    arr = {k: np.asarray(v, dtype=float) for k, v in out.items()}
    return NodeStates(arr["p"], arr["R"], arr["v"], arr["w"],
                      arr["a"] if accelerations else None, arr["al"] if accelerations else None)


def station_states(att: Attachment, ns: NodeStates):
    """Station positions (n, 3), section frames (n, 3, 3), velocities (n, 3), omegas (n, 3)
    from node states (module docstring)."""
    if att.one_per_node:
        r, Rn, v, w = ns.positions, ns.frames, ns.velocities, ns.omegas
    else:
        j = att.station_node
        r, Rn, v, w = ns.positions[j], ns.frames[j], ns.velocities[j], ns.omegas[j]
    if att.on_nodes:
        return r, Rn @ att.axes, v, w
    arm = np.einsum("nij,nj->ni", Rn, att.offsets)
    return r + arm, Rn @ att.axes, v + np.cross(w, arm), w
