"""Biot-Savart kernels of straight vortex segments (paper Eq. 71, App. C).

Pure vectorized functions, one broadcasting rule for all of them:

* field points ``points`` have shape ``(N, 3)`` [m];
* segments are given by start points ``a`` and end points ``b``, each
  ``(M, 3)`` [m] (or a start point and a unit direction for semi-infinite
  legs);
* the velocity returned has shape ``(N, M, 3)`` [m/s] **per unit
  circulation** (1 m^2/s) of each segment, circulation positive along
  ``a -> b`` (right-hand rule).

Normal-wash functions return ``(N, M)`` = ``n_i . v_ij`` and work in chunks
of field points so that no intermediate exceeds about
``CHUNK_PAIRS`` point-segment pairs.

Core cut-off (singular filaments, no smoothing)
-----------------------------------------------
A finite segment contributes exactly zero at a point whose distance ``h``
from the segment's *line* satisfies ``h <= CORE_RELATIVE * |b - a|``; a
semi-infinite leg from ``a`` contributes zero where
``h <= CORE_RELATIVE * |p - a|`` (the point is within the angle
``CORE_RELATIVE`` of the leg's line as seen from its start). Outside the
cut-off the velocity is the exact filament value. ``CORE_RELATIVE = 1e-10``
sits well above the rounding noise of ``h`` (~1e-16 of the segment length,
so points *on* a segment's line are reliably cut) and far below any
physical distance: collocation points are never cut, even by a 1e7 m long
trailing leg (cut radius 1 mm), while a point placed on a segment (a force
point on its own bound segment, a vertex shared by adjacent surfaces) gets
zero self-induction, the principal value for a straight filament. No
smoothing core is applied; a caller that convects points close to
filaments (free wake) must regularize itself.
"""
from __future__ import annotations

import numpy as np

from aero.errors import AeroInputError

__all__ = [
    "CORE_RELATIVE",
    "CHUNK_PAIRS",
    "segment_velocity",
    "semi_infinite_velocity",
    "ring_segments",
    "ring_velocity",
    "trailing_legs_velocity",
    "segment_normalwash",
    "semi_infinite_normalwash",
    "grid_ring_normalwash",
]

CORE_RELATIVE = 1e-10
"""Relative core cut-off: see the module docstring."""

CHUNK_PAIRS = 1_000_000
"""Upper bound on point-segment pairs per chunk in the normal-wash kernels."""

_FOUR_PI = 4.0 * np.pi


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product of (..., 3) arrays (broadcasting), the same arithmetic as ``np.cross``
    (u1 v2 - u2 v1, ...) without its axis handling: ~10x faster on the small arrays of one
    time step."""
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    v0, v1, v2 = v[..., 0], v[..., 1], v[..., 2]
    out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    out[..., 0] = u1 * v2 - u2 * v1
    out[..., 1] = u2 * v0 - u0 * v2
    out[..., 2] = u0 * v1 - u1 * v0
    return out


def _finite_components(p, a, b):
    """Velocity components of finite segments; p (N,1,3) style broadcasting.

    Parameters are arrays broadcastable to ``(N, M, 3)``; returns three
    ``(N, M)`` arrays (vx, vy, vz) per unit circulation.
    """
    r1x, r1y, r1z = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1], p[..., 2] - a[..., 2]
    r2x, r2y, r2z = p[..., 0] - b[..., 0], p[..., 1] - b[..., 1], p[..., 2] - b[..., 2]
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    c2 = cx * cx + cy * cy + cz * cz
    n1 = np.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = np.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    r0x, r0y, r0z = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1], b[..., 2] - a[..., 2]
    l2 = r0x * r0x + r0y * r0y + r0z * r0z
    # h^2 = |r1 x r2|^2 / |r0|^2 ; cut where h <= eps |r0|  <=>  c2 <= eps^2 |r0|^4
    ok = c2 > (CORE_RELATIVE * CORE_RELATIVE) * l2 * l2
    with np.errstate(divide="ignore", invalid="ignore"):
        dot = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2
        f = np.where(ok, dot / (_FOUR_PI * c2), 0.0)
    return f * cx, f * cy, f * cz


def _semi_infinite_components(p, a, d):
    """Velocity components of legs from ``a`` to infinity along unit ``d``."""
    rx, ry, rz = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1], p[..., 2] - a[..., 2]
    dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
    cx = dy * rz - dz * ry
    cy = dz * rx - dx * rz
    cz = dx * ry - dy * rx
    c2 = cx * cx + cy * cy + cz * cz
    r2 = rx * rx + ry * ry + rz * rz
    ok = c2 > (CORE_RELATIVE * CORE_RELATIVE) * r2
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(ok, (1.0 + (dx * rx + dy * ry + dz * rz) / np.sqrt(r2)) / (_FOUR_PI * c2), 0.0)
    return f * cx, f * cy, f * cz


def _as_points(x, name):
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise AeroInputError(f"{name} must have shape (n, 3), got {x.shape}")
    return x


def segment_velocity(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Velocity induced by straight segments ``a -> b`` of unit circulation.

    Parameters
    ----------
    points : (N, 3) array [m]
        Field points.
    a, b : (M, 3) arrays [m]
        Segment start and end points.

    Returns
    -------
    (N, M, 3) array [m/s per m^2/s]
        ``v[i, k]`` induced at ``points[i]`` by segment ``k``; zero inside
        the core cut-off (module docstring).
    """
    p = _as_points(points, "points")[:, None, :]
    a = _as_points(a, "a")[None, :, :]
    b = _as_points(b, "b")[None, :, :]
    return np.stack(_finite_components(p, a, b), axis=-1)


def semi_infinite_velocity(points: np.ndarray, a: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Velocity induced by semi-infinite legs from ``a`` to infinity along ``direction``.

    Parameters
    ----------
    points : (N, 3) array [m]
    a : (M, 3) array [m]
        Leg start points; circulation positive from ``a`` towards infinity.
    direction : (3,) or (M, 3) array
        Leg direction (normalized here).

    Returns
    -------
    (N, M, 3) array [m/s per m^2/s]
    """
    p = _as_points(points, "points")[:, None, :]
    a = _as_points(a, "a")
    d = np.broadcast_to(np.asarray(direction, dtype=float), a.shape)
    d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return np.stack(_semi_infinite_components(p, a[None], d[None]), axis=-1)


def ring_segments(rings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split vortex rings into their four segments.

    Parameters
    ----------
    rings : (R, 4, 3) array [m]
        Ring vertices in traversal order; circulation follows that order.

    Returns
    -------
    a, b : (R, 4, 3) arrays
        Segment ``k`` of ring ``r`` runs ``rings[r, k] -> rings[r, (k+1) % 4]``.
    """
    rings = np.asarray(rings, dtype=float)
    return rings, np.roll(rings, -1, axis=1)


def ring_velocity(points: np.ndarray, rings: np.ndarray) -> np.ndarray:
    """Velocity induced by vortex rings of unit circulation.

    Parameters
    ----------
    points : (N, 3) array [m]
    rings : (R, 4, 3) array [m], vertices in traversal order.

    Returns
    -------
    (N, R, 3) array [m/s per m^2/s]: sum of the ring's four segments.
    """
    a, b = ring_segments(rings)
    v = segment_velocity(points, a.reshape(-1, 3), b.reshape(-1, 3))
    return v.reshape(v.shape[0], -1, 4, 3).sum(axis=2)


def trailing_legs_velocity(points: np.ndarray, a: np.ndarray, b: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Velocity of the two trailing legs at the ends of a ring edge ``a -> b``.

    The leg from ``a`` to infinity minus the leg from ``b`` to infinity
    (i.e. the leg from infinity to ``b``), along ``direction``. An
    infinitely long flat wake strip of constant circulation behind a
    trailing-edge ring segment ``a -> b`` is these legs *plus* the segment
    ``b -> a``; added to the ring, that segment cancels the ring's trailing
    segment and leaves the steady horseshoe wake of a vortex-ring lattice.

    Returns
    -------
    (N, M, 3) array [m/s per m^2/s]
    """
    return semi_infinite_velocity(points, a, direction) - semi_infinite_velocity(points, b, direction)


def _chunked_normalwash(points, normals, n_segments, block):
    points = _as_points(points, "points")
    normals = _as_points(normals, "normals")
    if normals.shape != points.shape:
        raise AeroInputError(f"normals must have shape {points.shape}, got {normals.shape}")
    n = points.shape[0]
    out = np.empty((n, n_segments))
    step = max(1, CHUNK_PAIRS // max(n_segments, 1))
    for start in range(0, n, step):
        sl = slice(start, min(start + step, n))
        vx, vy, vz = block(points[sl, None, :])
        nrm = normals[sl]
        out[sl] = vx * nrm[:, 0:1] + vy * nrm[:, 1:2] + vz * nrm[:, 2:3]
    return out


def segment_normalwash(points: np.ndarray, normals: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Normal-wash matrix of finite segments, chunked over field points.

    Parameters
    ----------
    points, normals : (N, 3) arrays ([m], unit)
    a, b : (M, 3) arrays [m]

    Returns
    -------
    (N, M) array [m/s per m^2/s]: ``normals[i] . v(points[i]; segment k)``.
    """
    a = _as_points(a, "a")[None]
    b = _as_points(b, "b")[None]
    return _chunked_normalwash(points, normals, a.shape[1], lambda p: _finite_components(p, a, b))


def semi_infinite_normalwash(points: np.ndarray, normals: np.ndarray, a: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Normal-wash matrix of semi-infinite legs, chunked over field points.

    Returns
    -------
    (N, M) array [m/s per m^2/s]
    """
    a = _as_points(a, "a")
    d = np.broadcast_to(np.asarray(direction, dtype=float), a.shape)
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True))[None]
    return _chunked_normalwash(points, normals, a.shape[0], lambda p: _semi_infinite_components(p, a[None], d))


def grid_ring_normalwash(points: np.ndarray, normals: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Normal wash of every ring of a structured vortex-ring grid.

    The grid has vertices ``V[i, j]``, ``(nr+1, nc+1, 3)``; ring ``(i, j)``
    is traversed ``V[i,j] -> V[i+1,j] -> V[i+1,j+1] -> V[i,j+1]``. Shared
    edges are evaluated once (oriented edge incidence, App. C): the
    "spanwise" edges ``V[i,j] -> V[i,j+1]`` and the "chordwise" edges
    ``V[i,j] -> V[i+1,j]`` are each computed one time and combined,
    about half the work of four segments per ring.

    Parameters
    ----------
    points, normals : (N, 3) arrays
    vertices : (nr+1, nc+1, 3) array [m]

    Returns
    -------
    (N, nr, nc) array [m/s per m^2/s]
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 3 or v.shape[2] != 3 or v.shape[0] < 2 or v.shape[1] < 2:
        raise AeroInputError(f"vertices must have shape (nr+1, nc+1, 3) with nr, nc >= 1, got {v.shape}")
    nr, nc = v.shape[0] - 1, v.shape[1] - 1
    span_a, span_b = v[:, :-1].reshape(-1, 3), v[:, 1:].reshape(-1, 3)
    chord_a, chord_b = v[:-1, :].reshape(-1, 3), v[1:, :].reshape(-1, 3)
    w = segment_normalwash(points, normals, np.vstack([span_a, chord_a]), np.vstack([span_b, chord_b]))
    n = w.shape[0]
    ws = w[:, : span_a.shape[0]].reshape(n, nr + 1, nc)
    wc = w[:, span_a.shape[0]:].reshape(n, nr, nc + 1)
    return wc[:, :, :-1] + ws[:, 1:, :] - wc[:, :, 1:] - ws[:, :-1, :]
