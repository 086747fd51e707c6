"""The descriptor pencil of Eq. (21) with a structured wake block, never formed densely.

With A1 = S + L R and B1 = L_B R_B (:class:`analyses.structured.StructuredGenerator`)
the blocks of

    E = blkdiag(I, M_e, I),
    L = [[0, I, 0], [-K_e, -C_e, U C1], [U^2 B1 Nq1, U B1 Nv, U A1]]      (Eq. 20-21)

act on vectors in O(n_w (k + k_B) + nnz(S)) work: B1 Nq1 = L_B (R_B Nq1) and
B1 Nv = L_B (R_B Nv) are applied through their factors, A1 through its sparse
and low-rank parts. E is returned as a sparse matrix (it is block diagonal
and speed independent). This module gives what the eigen path needs beyond
the Schur complement: the products E V, L V, E^H W, L^H W and the Frobenius
norms for the Eq. (22) residuals, and the speed action of Eq. (37),

    d lam / dU = w^H (dL/dU) v / (w^H E v),   dE/dU = 0,
    dL/dU = [[0, 0, 0], [-dK_e, -dC_e, C1], [2 U B1 Nq1, B1 Nv, A1]],

with dC_e = -(D1 Nv + Ddot1 Nq1), dK_e = -2 U D1 Nq1 (Eq. 19-20).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from analyses.descriptor import Primitives, effective_structure
from analyses.errors import AnalysisInputError
from analyses.structured import StructuredGenerator

__all__ = ["StructuredPencil"]


class StructuredPencil:
    """Products and norms of the Eq. (21) pencil for a structured wake (module docstring).

    Parameters
    ----------
    prims : primitive set whose A1, B1 equal the generator (checked by random probes).
    generator : StructuredGenerator of A1, B1.
    """

    def __init__(self, prims: Primitives, generator: StructuredGenerator):
        if not isinstance(generator, StructuredGenerator):
            raise AnalysisInputError(f"generator must be a StructuredGenerator, got {type(generator).__name__}")
        if prims.n_w == 0:
            raise AnalysisInputError("a structured generator needs wake states (n_w > 0)")
        generator.check(prims.A1, prims.B1)
        p, g = prims, generator
        self.prims, self.generator, self.blocks = p, g, p.blocks
        self.Gq = g.input_right @ p.Nq1        # (k_B, n_q): B1 Nq1 = L_B Gq
        self.Gv = g.input_right @ p.Nv         # (k_B, n_q): B1 Nv = L_B Gv
        self.Me = effective_structure(p, 0.0)[0]
        n_q, n_w = p.n_q, p.n_w
        self.E = sp.block_diag([sp.identity(n_q), sp.csr_matrix(self.Me), sp.identity(n_w)], format="csr")
        self.norm_E = float(np.sqrt(n_q + np.sum(np.abs(self.Me) ** 2) + n_w))
        self._sq = dict(C1=np.sum(np.abs(p.C1) ** 2), Bq=np.sum(np.abs(g.input_left @ self.Gq) ** 2),
                        Bv=np.sum(np.abs(g.input_left @ self.Gv) ** 2), A=g.norm_A() ** 2)
        self._LBh = g.input_left.conj().T.copy()
        self._dC = p.D1 @ p.Nv + p.Ddot1 @ p.Nq1
        self._dK = p.D1 @ p.Nq1

    def _split(self, X):
        b = self.blocks
        return X[b.slice("q")], X[b.slice("v")], X[b.slice("wake")]

    def norm_L(self, U: float) -> float:
        """Frobenius norm of L at speed U [m/s] (equal to numpy's norm of the assembled L)."""
        _, Ce, Ke = effective_structure(self.prims, U)
        s = self._sq
        sq = (self.prims.n_q + np.sum(np.abs(Ke) ** 2) + np.sum(np.abs(Ce) ** 2)
              + U**2 * (s["C1"] + s["Bv"] + s["A"]) + U**4 * s["Bq"])
        return float(np.sqrt(sq))

    def L_times(self, U: float, V: np.ndarray) -> np.ndarray:
        """L V at speed U for V (n,) or (n, c)."""
        p, g = self.prims, self.generator
        q, v, z = self._split(V)
        _, Ce, Ke = effective_structure(p, U)
        top = v
        mid = -(Ke @ q) - Ce @ v + U * (p.C1 @ z)
        bot = g.input_left @ (U**2 * (self.Gq @ q) + U * (self.Gv @ v)) + U * g.matvec(z)
        return np.concatenate([top, mid, bot])

    def Lh_times(self, U: float, W: np.ndarray) -> np.ndarray:
        """L^H W at speed U for W (n,) or (n, c)."""
        p, g = self.prims, self.generator
        wq, wv, wz = self._split(W)
        _, Ce, Ke = effective_structure(p, U)
        bz = self._LBh @ wz
        top = -(Ke.conj().T @ wv) + U**2 * (self.Gq.conj().T @ bz)
        mid = wq - Ce.conj().T @ wv + U * (self.Gv.conj().T @ bz)
        bot = U * (p.C1.conj().T @ wv) + U * g.rmatvec(wz)
        return np.concatenate([top, mid, bot])

    def dL_times(self, U: float, V: np.ndarray) -> np.ndarray:
        """(dL/dU) V at speed U (module docstring) for V (n,) or (n, c)."""
        p, g = self.prims, self.generator
        q, v, z = self._split(V)
        mid = 2.0 * U * (self._dK @ q) + self._dC @ v + p.C1 @ z
        bot = g.input_left @ (2.0 * U * (self.Gq @ q) + self.Gv @ v) + g.matvec(z)
        return np.concatenate([np.zeros_like(mid), mid, bot])

    def dlambda_dspeed(self, U: float, lam, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Eq. (37) for the speed: d lam / dU [1/s per m/s] for pairs v, w (n,) or (n, k)."""
        num = np.sum(np.conj(w) * self.dL_times(U, v), axis=0)
        den = np.sum(np.conj(w) * (self.E @ v), axis=0)
        if np.any(den == 0):
            raise AnalysisInputError("w^H E v = 0: eigenvalue is not simple, Eq. (37) does not apply")
        return num / den
