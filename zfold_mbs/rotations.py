"""Small rotation helpers shared by the structure and the coupling (pure numpy).

Frames: +x downstream (chord), +y outboard (span), +z up; a positive fold
rotation about +x lifts +y towards +z (``docs/conventions.md``).
"""
from __future__ import annotations

import numpy as np

__all__ = ["rotation_x", "hat"]


def rotation_x(angle: float) -> np.ndarray:
    """Rotation matrix (3, 3) about +x by ``angle`` [rad] (positive lifts +y towards +z)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def hat(v: np.ndarray) -> np.ndarray:
    """Skew matrices of vectors, shape (..., 3) -> (..., 3, 3), with hat(a) b = a x b."""
    v = np.asarray(v, dtype=float)
    z = np.zeros(v.shape[:-1])
    return np.stack([
        np.stack([z, -v[..., 2], v[..., 1]], -1),
        np.stack([v[..., 2], z, -v[..., 0]], -1),
        np.stack([-v[..., 1], v[..., 0], z], -1),
    ], -2)
