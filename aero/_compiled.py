"""Compiled (numba) Biot-Savart normal-wash kernel of straight segments.

Why compiled: the normal wash of M segments at N points is about 40
floating-point operations per point-segment pair. numpy evaluates them as
~40 separate passes over (N, M) temporaries (memory-bound; measured 2.1 ms
for 144 points x 1200 segments), one fused loop keeps them in registers
(~10x faster). It is the inner loop of every bound- and wake-influence
matrix (:mod:`aero.influence`), i.e. of the exact-geometry time marching
and of the linear model's operators on fine grids.

The formula is that of :func:`aero.kernels._finite_components` followed by
the normal projection of :func:`aero.kernels._chunked_normalwash`, with the
three divisions merged into one (no fast-math), so the two agree to
round-off (tests/aero/test_compiled_kernels.py: 1e-13 of the largest entry). Without numba installed
:mod:`aero.kernels` falls back to the numpy expression (``COMPILED`` False).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["COMPILED", "grid_ring_normalwash_compiled", "segment_normalwash_compiled", "warm_up"]

try:  # optional: numpy fallback in aero.kernels
    import numba
except ImportError:  # pragma: no cover - exercised only without numba
    numba = None

COMPILED = numba is not None

if COMPILED:
    # error_model="numpy": a zero divisor gives inf/nan like numpy (the cut-off selects 0.0 there);
    # segment coordinates in structure-of-arrays layout and a branch-free select let LLVM vectorize
    @numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
    def _kernel(points, normals, A, B, eps2, out):  # pragma: no cover - compiled
        """out[i, k] = normals[i] . v(points[i]; A[:, k] -> B[:, k]) per unit circulation."""
        n = points.shape[0]
        m = A.shape[1]
        four_pi = 4.0 * math.pi
        ax_, ay_, az_ = A[0], A[1], A[2]
        bx_, by_, bz_ = B[0], B[1], B[2]
        r0x_, r0y_, r0z_ = bx_ - ax_, by_ - ay_, bz_ - az_
        l2 = r0x_ * r0x_ + r0y_ * r0y_ + r0z_ * r0z_
        thr_ = eps2 * l2 * l2  # cut where h <= eps |r0|  <=>  |r1 x r2|^2 <= eps^2 |r0|^4
        for i in range(n):
            px, py, pz = points[i, 0], points[i, 1], points[i, 2]
            nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
            row = out[i]
            for k in range(m):
                r0x, r0y, r0z = r0x_[k], r0y_[k], r0z_[k]
                r1x, r1y, r1z = px - ax_[k], py - ay_[k], pz - az_[k]
                r2x, r2y, r2z = px - bx_[k], py - by_[k], pz - bz_[k]
                cx = r1y * r2z - r1z * r2y
                cy = r1z * r2x - r1x * r2z
                cz = r1x * r2y - r1y * r2x
                c2 = cx * cx + cy * cy + cz * cz
                n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
                n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
                d1 = r0x * r1x + r0y * r1y + r0z * r1z
                d2 = r0x * r2x + r0y * r2y + r0z * r2z
                # (d1 / n1 - d2 / n2) (c . n) / (4 pi c2) with one division
                w = (d1 * n2 - d2 * n1) * (cx * nx + cy * ny + cz * nz) / (four_pi * c2 * n1 * n2)
                row[k] = w if c2 > thr_[k] else 0.0


    @numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
    def _ring_grid(points, normals, V, eps2, out, sign):  # pragma: no cover - compiled
        """Ring wash of one vertex grid (nr+1, nc+1, 3) into out (N, nr, nc), as
        aero.kernels.grid_ring_normalwash: (wc_left + ws_below) - wc_right - ws_above.
        With sign = -1 the grid is a mirror image: its ring columns are added reversed."""
        nr, nc = V.shape[0] - 1, V.shape[1] - 1
        ns = (nr + 1) * nc
        A = np.empty((3, ns + nr * (nc + 1)))
        B = np.empty_like(A)
        e = 0
        for i in range(nr + 1):
            for j in range(nc):
                for d in range(3):
                    A[d, e] = V[i, j, d]
                    B[d, e] = V[i, j + 1, d]
                e += 1
        for i in range(nr):
            for j in range(nc + 1):
                for d in range(3):
                    A[d, e] = V[i, j, d]
                    B[d, e] = V[i + 1, j, d]
                e += 1
        w = np.empty((points.shape[0], A.shape[1]))
        _kernel(points, normals, A, B, eps2, w)
        for p in range(points.shape[0]):
            for i in range(nr):
                for j in range(nc):
                    r = ((w[p, ns + i * (nc + 1) + j] + w[p, (i + 1) * nc + j]) - w[p, ns + i * (nc + 1) + j + 1]) \
                        - w[p, i * nc + j]
                    if sign > 0:
                        out[p, i, j] = r
                    else:
                        out[p, i, nc - 1 - j] += r


def grid_ring_normalwash_compiled(points: np.ndarray, normals: np.ndarray, vertices: np.ndarray,
                                  image: np.ndarray | None, core_relative: float) -> np.ndarray:
    """(N, nr, nc) ring wash of a vertex grid, plus that of its mirror ``image`` (ring columns
    reversed) when given: :func:`aero.influence.grid_influence` in one compiled call."""
    pts = np.ascontiguousarray(points, dtype=float)
    nrm = np.ascontiguousarray(normals, dtype=float)
    v = np.ascontiguousarray(vertices, dtype=float)
    out = np.empty((pts.shape[0], v.shape[0] - 1, v.shape[1] - 1))
    eps2 = float(core_relative) ** 2
    _ring_grid(pts, nrm, v, eps2, out, 1)
    if image is not None:
        _ring_grid(pts, nrm, np.ascontiguousarray(image, dtype=float), eps2, out, -1)
    return out


def segment_normalwash_compiled(points: np.ndarray, normals: np.ndarray, a: np.ndarray, b: np.ndarray,
                                core_relative: float) -> np.ndarray:
    """(N, M) normal wash ``normals[i] . v(points[i]; a_k -> b_k)`` per unit circulation.

    points, normals : (N, 3); a, b : (M, 3) [m]; ``core_relative`` as
    :data:`aero.kernels.CORE_RELATIVE`. Requires numba (``COMPILED``).
    """
    out = np.empty((points.shape[0], a.shape[0]))
    _kernel(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(normals, dtype=float),
            np.ascontiguousarray(np.asarray(a, dtype=float).T), np.ascontiguousarray(np.asarray(b, dtype=float).T),
            float(core_relative) ** 2, out)
    return out


def warm_up() -> None:
    """Load (or compile, once per installation: ~2 s) the kernels now rather than inside the
    first time step of a run, so that per-step timings and real-time factors measure the physics."""
    if COMPILED:
        v = np.array([[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]])
        grid_ring_normalwash_compiled(np.array([[0.5, 0.5, 1.0]]), np.array([[0.0, 0.0, 1.0]]), v, v, 1e-10)
