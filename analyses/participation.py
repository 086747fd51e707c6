"""Left-right block participation (Eq. 33) and structural energy shares (Eq. 34).

With u_j = E^H w_j, so that u_j^H v_j = w_j^H E v_j = 1 (Eq. 22), the block
contraction over a state group g and its normalized share are

    chi_{j,g} = u_{j,g}^H v_{j,g},      p_{j,g} = |chi_{j,g}| / sum_h |chi_{j,h}|     (Eq. 33)

Groups are index sets over the full descriptor state; a structural
component usually contributes both its q and its v indices
(:func:`state_groups`). The shares are invariant under the common rephasing
of Eq. (79) and under the rescalings Eq. (22) allows.

The energy share of the displacement part q_j of a mode over per-group
stiffness matrices K_g (component beam strain energy, hinge potential) is

    U_{j,g} = 1/2 Re(q_j^H K_g q_j),    e_{j,g} = U_{j,g} / sum_h U_{j,h}     (Eq. 34)
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from analyses.descriptor import StateBlocks
from analyses.errors import AnalysisInputError

__all__ = ["Shares", "state_groups", "participation", "energy_shares"]


@dataclass(frozen=True, eq=False)
class Shares:
    """Named shares: names (g,), raw values (chi, complex, or energies [J]), shares (g,) summing to 1."""

    names: tuple
    values: np.ndarray
    shares: np.ndarray

    def as_dict(self) -> dict[str, float]:
        """{name: share}."""
        return {n: float(s) for n, s in zip(self.names, self.shares)}


def state_groups(blocks: StateBlocks, q_groups: Mapping[str, np.ndarray], *,
                 wake: bool = True) -> dict[str, np.ndarray]:
    """Full-state index sets from index sets over q: each group gets its q and its v indices.

    Parameters
    ----------
    blocks : named state blocks of the descriptor (q, v, wake).
    q_groups : {name: indices into q}, e.g. {"B1": [0, 1, 2], "J12": [9]}.
    wake : add a 'wake' group holding all wake states.
    """
    out = {}
    q0, v0 = blocks.slice("q").start, blocks.slice("v").start
    for name, idx in q_groups.items():
        idx = np.asarray(idx, dtype=int).ravel()
        if idx.size and (idx.min() < 0 or idx.max() >= blocks.n_q):
            raise AnalysisInputError(f"group {name!r} has q indices outside 0..{blocks.n_q - 1}")
        out[str(name)] = np.r_[q0 + idx, v0 + idx]
    if wake:
        if "wake" in out:
            raise AnalysisInputError("group name 'wake' is reserved for the wake states")
        out["wake"] = blocks.index("wake")
    return out


def participation(E: np.ndarray, v: np.ndarray, w: np.ndarray,
                  groups: Mapping[str, np.ndarray]) -> Shares:
    """Eq. (33) block participation of one eigenpair (v, w (n,)) over named state groups.

    The pair is rescaled internally so that w^H E v = 1. Values are chi_{j,g}.
    """
    v, w = np.asarray(v).ravel(), np.asarray(w).ravel()
    u = E.conj().T @ w
    s = np.vdot(u, v)
    if s == 0:
        raise AnalysisInputError("w^H E v = 0: the pair is not normalizable by Eq. (22)")
    u = u / np.conj(s)
    names = tuple(groups)
    chi = np.array([np.vdot(u[groups[g]], v[groups[g]]) for g in names])
    tot = np.abs(chi).sum()
    if tot == 0:
        raise AnalysisInputError("the groups carry no participation of this pair")
    return Shares(names, chi, np.abs(chi) / tot)


def energy_shares(q: np.ndarray, stiffness: Mapping[str, np.ndarray]) -> Shares:
    """Eq. (34) energy shares of a displacement vector q (n_q,) over per-group stiffness K_g (n_q, n_q).

    Values are U_g = 1/2 Re(q^H K_g q) [J for q in physical units].
    """
    q = np.asarray(q).ravel()
    names = tuple(stiffness)
    vals = []
    for g in names:
        K = np.asarray(stiffness[g])
        if K.shape != (q.size, q.size):
            raise AnalysisInputError(f"stiffness {g!r} has shape {K.shape}, expected {(q.size, q.size)}")
        vals.append(0.5 * np.real(np.vdot(q, K @ q)))
    vals = np.array(vals)
    tot = vals.sum()
    if not tot > 0:
        raise AnalysisInputError(f"total structural energy {tot} is not positive")
    return Shares(names, vals, vals / tot)
