"""Shed-wake storage and convection for the time-marching UVLM (Eq. 14b, 73).

Each surface sheds a sheet of vortex rings from a wake-start vertex row
given by the solver: the last row of its ring vertices (a quarter panel
behind the trailing edge) or a quarter wake row behind the trailing edge
(:mod:`aero.unsteady`, *Wake placement*; the shed row bridging the gap is
the solver's). The sheet is stored as a vertex grid ``(rows+1, nv+1, 3)``
per surface, newest row first: vertex row 0 is always the current wake
start, vertex row ``m`` is the wake start of ``m`` steps ago convected
``m`` times. Ring ``(m, j)``
lies between vertex rows ``m`` and ``m+1`` and uses the lattice traversal
rule (:mod:`aero.lattice`), so a wake ring carrying the trailing-edge ring's
circulation cancels the shared trailing segment exactly.

Wake circulation is kept as the *trailing-edge history*
``history[m] = Gamma_TE(t_{n-1-m})`` for all strips (S of them, ordered as
:attr:`aero.lattice.Lattice.trailing_edge_panels`); which ring carries which
history entry depends on the Kutta scheme (:mod:`aero.unsteady`).

Truncation. At most ``max_rows`` rings per strip are kept. When a new row is
shed into a full sheet, the oldest ring and its circulation are discarded
(the free end then acts as a lumped vortex of the circulation that remains;
with a wake much longer than the chord its influence on the wing is small,
and it is the discrete counterpart of the outflow end of Eq. (73)).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from aero.errors import AeroInputError

__all__ = ["WakeSnapshot", "WakeSheet"]


@dataclass(frozen=True)
class WakeSnapshot:
    """Copy of the wake at one step (for animation and post-processing).

    Attributes
    ----------
    grids : tuple of (rows+1, nv+1, 3) arrays [m]
        Vertex grids of the real (non-image) wake, newest row first.
    gamma : (rows, S) array [m^2/s]
        Ring circulation, row-major ``(row, strip)``.
    """

    grids: tuple
    gamma: np.ndarray


class WakeSheet:
    """Mutable wake state: vertex rows and trailing-edge circulation history.

    Parameters
    ----------
    span_panels : sequence of int
        ``nv`` of every surface.
    max_rows : int
        Ring rows kept per strip (truncation length), >= 1.
    """

    def __init__(self, span_panels: Sequence[int], max_rows: int):
        if isinstance(max_rows, bool) or not isinstance(max_rows, (int, np.integer)) or max_rows < 1:
            raise AeroInputError(f"wake_rows must be an integer >= 1, got {max_rows!r}")
        self.max_rows = int(max_rows)
        self.span_panels = tuple(int(nv) for nv in span_panels)
        self._grids = [np.zeros((self.max_rows + 1, nv + 1, 3)) for nv in self.span_panels]
        self.n_strips = int(sum(self.span_panels))
        self.history = np.zeros((self.max_rows, self.n_strips))
        self.n_vertex_rows = 0

    @property
    def n_rows(self) -> int:
        """Number of ring rows currently present (vertex rows - 1, >= 0)."""
        return max(self.n_vertex_rows - 1, 0)

    def grids(self, rows: int | None = None) -> tuple[np.ndarray, ...]:
        """Views of the present vertex grids, ``(rows+1, nv+1, 3)`` per surface.

        Parameters
        ----------
        rows : int, optional
            Return only the newest ``rows`` ring rows (default: all present).
        """
        r = self.n_rows if rows is None else min(int(rows), self.n_rows)
        return tuple(g[: r + 1] for g in self._grids)

    def vertices(self) -> np.ndarray:
        """(n, 3) all present vertices (the points :meth:`advance` convects), surface by surface."""
        return np.vstack([g[: self.n_vertex_rows].reshape(-1, 3) for g in self._grids])

    def advance(self, trailing_edges: Sequence[np.ndarray], displacement: np.ndarray) -> None:
        """Convect the present vertices and attach the current trailing edge as row 0.

        Parameters
        ----------
        trailing_edges : sequence of (nv+1, 3) arrays [m]
            Current wake-start vertex row of every surface.
        displacement : (3,) array or (n, 3) array [m]
            Displacement of every present vertex over the step, either
            uniform (prescribed wake, ``U_inf dt``) or per vertex in the order
            of :meth:`vertices` (free wake).
        """
        disp = np.asarray(displacement, dtype=float)
        keep = min(self.n_vertex_rows, self.max_rows)
        offset = 0
        for g, te, nv in zip(self._grids, trailing_edges, self.span_panels):
            te = np.asarray(te, dtype=float)
            if te.shape != (nv + 1, 3):
                raise AeroInputError(f"trailing edge must have shape {(nv + 1, 3)}, got {te.shape}")
            if disp.ndim == 1:
                d = disp
            else:
                n = self.n_vertex_rows * (nv + 1)
                d = disp[offset: offset + n].reshape(self.n_vertex_rows, nv + 1, 3)[:keep]
                offset += n
            g[1: keep + 1] = g[:keep] + d
            g[0] = te
        self.n_vertex_rows = keep + 1

    def push_history(self, gamma_te: np.ndarray) -> None:
        """Prepend the newest trailing-edge circulation ``(S,)``; the oldest entry drops out."""
        self.history[1:] = self.history[:-1].copy()
        self.history[0] = gamma_te

    def snapshot(self, ring_gamma: np.ndarray) -> WakeSnapshot:
        """Frozen copy of the present wake with the given ring circulation ``(rows, S)``."""
        g = tuple(np.array(x) for x in self.grids())
        return WakeSnapshot(grids=g, gamma=np.array(ring_gamma, dtype=float))
