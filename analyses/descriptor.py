"""Coupled descriptor pencil (E, L) from the aeroelastic primitive set, Eq. (18)-(21), (35).

The primitive set P = {A1, B1, C1, D1, Ddot1, Nq1, Nv, Ms, Cs, Ks} and the
speed U [m/s] map to the pencil E x' = L x with x = [q, v, z_w] by the exact
speed factors of Eq. (19) and the algebraic assembly of Eq. (20)-(21):

    M_e = M_s - Ddot1 Nv
    C_e = C_s - U (D1 Nv + Ddot1 Nq1)
    K_e = K_s - U^2 D1 Nq1
    E = blkdiag(I, M_e, I)
    L = [[0, I, 0], [-K_e, -C_e, U C1], [U^2 B1 Nq1, U B1 Nv, U A1]]

The aerodynamic output is already pulled back to generalized forces inside
C1, D1, Ddot1 by the caller (Eq. 16). Speed derivatives follow from the
U and U^2 factors; derivatives for a primitive perturbation dP follow by the
product rule (Appendix E). The reduced variants use the same assembly:
:func:`project_wake` applies the Petrov-Galerkin wake projection of Eq. (35),
:func:`truncate_structure` keeps a subset of structural coordinates.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from analyses.errors import AnalysisInputError

__all__ = [
    "PRIMITIVE_NAMES",
    "StateBlocks",
    "Primitives",
    "Pencil",
    "effective_structure",
    "assemble",
    "speed_derivative",
    "PencilFamily",
    "primitive_derivative",
    "project_wake",
    "truncate_structure",
]

PRIMITIVE_NAMES = ("A1", "B1", "C1", "D1", "Ddot1", "Nq1", "Nv", "Ms", "Cs", "Ks")


def _shapes(n_q: int, m: int, n_w: int) -> dict[str, tuple[int, int]]:
    return {"A1": (n_w, n_w), "B1": (n_w, m), "C1": (n_q, n_w), "D1": (n_q, m),
            "Ddot1": (n_q, m), "Nq1": (m, n_q), "Nv": (m, n_q),
            "Ms": (n_q, n_q), "Cs": (n_q, n_q), "Ks": (n_q, n_q)}


class StateBlocks:
    """Named blocks of the descriptor state x = [q, v, wake] (Eq. 21).

    Parameters
    ----------
    n_q : number of structural coordinates (q and v each have n_q states).
    n_w : number of wake states.
    """

    names = ("q", "v", "wake")

    def __init__(self, n_q: int, n_w: int):
        self.n_q, self.n_w = int(n_q), int(n_w)
        self._slices = {"q": slice(0, n_q), "v": slice(n_q, 2 * n_q),
                        "wake": slice(2 * n_q, 2 * n_q + n_w)}

    @property
    def size(self) -> int:
        """Total number of descriptor states, 2 n_q + n_w."""
        return 2 * self.n_q + self.n_w

    def slice(self, name: str) -> slice:
        """Slice of block `name` ('q', 'v' or 'wake') in the state vector."""
        if name not in self._slices:
            raise AnalysisInputError(f"unknown state block {name!r}; expected one of {self.names}")
        return self._slices[name]

    def index(self, name: str) -> np.ndarray:
        """Integer indices of block `name` in the state vector."""
        s = self.slice(name)
        return np.arange(s.start, s.stop)

    def __repr__(self) -> str:
        return f"StateBlocks(n_q={self.n_q}, n_w={self.n_w})"


@dataclass(frozen=True, eq=False)
class Primitives:
    """Speed-independent primitive blocks of the coupled model (Eq. 19-21).

    Attributes
    ----------
    A1 : (n_w, n_w) wake generator per unit speed [1/m].
    B1 : (n_w, m) wake input per unit speed.
    C1 : (n_q, n_w) wake-to-generalized-force output per unit speed.
    D1 : (n_q, m) direct (feedthrough) block per unit speed.
    Ddot1 : (n_q, m) pressure-rate block (speed independent; not a time derivative).
    Nq1 : (m, n_q) normal-flow displacement sensitivity per unit speed, N_q = U Nq1 (Eq. 13).
    Nv : (m, n_q) normal-flow velocity sensitivity.
    Ms, Cs, Ks : (n_q, n_q) structural mass, damping, stiffness.
    partitions : optional named index sets over q, e.g. {"B1": [0, 1, 2], "J12": [9]}.
    """

    A1: np.ndarray
    B1: np.ndarray
    C1: np.ndarray
    D1: np.ndarray
    Ddot1: np.ndarray
    Nq1: np.ndarray
    Nv: np.ndarray
    Ms: np.ndarray
    Cs: np.ndarray
    Ks: np.ndarray
    partitions: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self):
        for name in PRIMITIVE_NAMES:
            a = np.asarray(getattr(self, name))
            if a.dtype.kind not in "fciu":
                raise AnalysisInputError(f"primitive {name} must be numeric, got dtype {a.dtype}")
            if a.dtype.kind in "iu":
                a = a.astype(float)
            if a.ndim != 2:
                raise AnalysisInputError(f"primitive {name} must be a 2-D matrix, got shape {a.shape}")
            object.__setattr__(self, name, a.copy())
        n_q, m, n_w = self.Ms.shape[0], self.Nq1.shape[0], self.A1.shape[0]
        for name, shape in _shapes(n_q, m, n_w).items():
            got = getattr(self, name).shape
            if got != shape:
                raise AnalysisInputError(
                    f"primitive {name} has shape {got}, expected {shape} "
                    f"for n_q={n_q}, m={m}, n_w={n_w}")
            if not np.all(np.isfinite(getattr(self, name))):
                raise AnalysisInputError(f"primitive {name} contains non-finite entries")
        parts = {}
        for key, idx in dict(self.partitions).items():
            idx = np.asarray(idx, dtype=int).ravel()
            if idx.size and (idx.min() < 0 or idx.max() >= n_q):
                raise AnalysisInputError(f"partition {key!r} has indices outside 0..{n_q - 1}")
            parts[str(key)] = idx
        object.__setattr__(self, "partitions", parts)

    @property
    def n_q(self) -> int:
        """Number of structural coordinates."""
        return self.Ms.shape[0]

    @property
    def n_ports(self) -> int:
        """Number of aerodynamic input ports m (control points)."""
        return self.Nq1.shape[0]

    @property
    def n_w(self) -> int:
        """Number of wake states."""
        return self.A1.shape[0]

    @property
    def blocks(self) -> StateBlocks:
        """Named state blocks of the assembled descriptor."""
        return StateBlocks(self.n_q, self.n_w)


@dataclass(frozen=True, eq=False)
class Pencil:
    """Descriptor pencil E x' = L x at speed U [m/s] (Eq. 21); E, L are (n, n)."""

    E: np.ndarray
    L: np.ndarray
    speed: float
    blocks: StateBlocks


def _speed(U) -> float:
    U = float(U)
    if not np.isfinite(U):
        raise AnalysisInputError(f"speed U must be finite, got {U}")
    return U


def effective_structure(prims: Primitives, U: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Effective mass, damping and stiffness (M_e, C_e, K_e) of Eq. (20), each (n_q, n_q)."""
    U = _speed(U)
    p = prims
    Me = p.Ms - p.Ddot1 @ p.Nv
    Ce = p.Cs - U * (p.D1 @ p.Nv + p.Ddot1 @ p.Nq1)
    Ke = p.Ks - U**2 * (p.D1 @ p.Nq1)
    return Me, Ce, Ke


def _blocks_to_pencil(Me, Ce, Ke, Lqz, Lzq, Lzv, Lzz, unit, n_w, U, blocks) -> Pencil:
    # unit = 1 for the pencil itself, 0 for a derivative (the identity blocks are constant);
    # block layout (q, q', z) of Eq. (21), filled in place (np.block costs more than the copies)
    n_q = Me.shape[0]
    dtype = np.result_type(Me, Ce, Ke, Lqz, Lzq, Lzv, Lzz)
    n = 2 * n_q + n_w
    q, v = slice(0, n_q), slice(n_q, 2 * n_q)
    z = slice(2 * n_q, n)
    E = np.zeros((n, n), dtype=dtype)
    L = np.zeros((n, n), dtype=dtype)
    i_q, i_z = np.arange(n_q), np.arange(2 * n_q, n)
    E[i_q, i_q] = unit
    E[v, v] = Me
    E[i_z, i_z] = unit
    L[i_q, n_q + i_q] = unit
    L[v, q] = -Ke
    L[v, v] = -Ce
    L[v, z] = Lqz
    L[z, q] = Lzq
    L[z, v] = Lzv
    L[z, z] = Lzz
    return Pencil(E=E, L=L, speed=U, blocks=blocks)


def assemble(prims: Primitives, U: float) -> Pencil:
    """Assemble the descriptor pencil (E, L) at speed U [m/s] by Eq. (20)-(21) exactly.

    Returns
    -------
    Pencil with E, L of shape (2 n_q + n_w, 2 n_q + n_w).
    """
    U = _speed(U)
    p = prims
    Me, Ce, Ke = effective_structure(p, U)
    return _blocks_to_pencil(Me, Ce, Ke, U * p.C1, U**2 * (p.B1 @ p.Nq1), U * (p.B1 @ p.Nv),
                             U * p.A1, 1.0, p.n_w, U, p.blocks)


def speed_derivative(prims: Primitives, U: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact (dE/dU, dL/dU) from the U and U^2 factors of Eq. (19)-(21); units 1/(m/s)."""
    U = _speed(U)
    p = prims
    n_q, n_w = p.n_q, p.n_w
    dCe = -(p.D1 @ p.Nv + p.Ddot1 @ p.Nq1)
    dKe = -2.0 * U * (p.D1 @ p.Nq1)
    pen = _blocks_to_pencil(np.zeros((n_q, n_q)), dCe, dKe, p.C1, 2.0 * U * (p.B1 @ p.Nq1),
                            p.B1 @ p.Nv, p.A1, 0.0, n_w, U, p.blocks)
    return pen.E, pen.L


class PencilFamily:
    """:func:`assemble` and :func:`speed_derivative` of one primitive set at many speeds.

    The speed-free products (M_e, D1 Nv + Ddot1 Nq1, D1 Nq1, B1 Nq1, B1 Nv) are formed
    once; every pencil and derivative is then the one :func:`assemble` /
    :func:`speed_derivative` return, bit for bit (the same operations in the same
    order). For sweeps that assemble the pencil at every step (dense tracking).
    """

    def __init__(self, prims: Primitives):
        p = self.prims = prims
        self._Me = p.Ms - p.Ddot1 @ p.Nv
        self._DC = p.D1 @ p.Nv + p.Ddot1 @ p.Nq1
        self._DK = p.D1 @ p.Nq1
        self._Bq = p.B1 @ p.Nq1
        self._Bv = p.B1 @ p.Nv
        self._dCe = -self._DC
        self._zero = np.zeros((p.n_q, p.n_q))

    def pencil(self, U: float) -> Pencil:
        """``assemble(prims, U)``."""
        U = _speed(U)
        p = self.prims
        Ce = p.Cs - U * self._DC
        Ke = p.Ks - U**2 * self._DK
        return _blocks_to_pencil(self._Me, Ce, Ke, U * p.C1, U**2 * self._Bq, U * self._Bv,
                                 U * p.A1, 1.0, p.n_w, U, p.blocks)

    def speed_derivative(self, U: float) -> tuple[np.ndarray, np.ndarray]:
        """``speed_derivative(prims, U)``: (dE/dU, dL/dU)."""
        U = _speed(U)
        p = self.prims
        pen = _blocks_to_pencil(self._zero, self._dCe, -2.0 * U * self._DK, p.C1, 2.0 * U * self._Bq,
                                self._Bv, p.A1, 0.0, p.n_w, U, p.blocks)
        return pen.E, pen.L


def primitive_derivative(prims: Primitives, U: float,
                         dP: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(dE, dL) at fixed speed U for primitive derivatives dP (product rule on Eq. 20-21).

    Parameters
    ----------
    prims : primitives at the evaluation point.
    U : speed [m/s].
    dP : mapping primitive name -> derivative matrix (same shape as the primitive);
        missing names are taken as zero.
    """
    U = _speed(U)
    p = prims
    shapes = _shapes(p.n_q, p.n_ports, p.n_w)
    d = {}
    for name in PRIMITIVE_NAMES:
        if name in dP:
            a = np.asarray(dP[name])
            if a.shape != shapes[name]:
                raise AnalysisInputError(f"derivative dP[{name!r}] has shape {a.shape}, expected {shapes[name]}")
            d[name] = a
        else:
            d[name] = np.zeros(shapes[name])
    unknown = set(dP) - set(PRIMITIVE_NAMES)
    if unknown:
        raise AnalysisInputError(f"unknown primitive name(s) in dP: {sorted(unknown)}")
    dMe = d["Ms"] - d["Ddot1"] @ p.Nv - p.Ddot1 @ d["Nv"]
    dCe = d["Cs"] - U * (d["D1"] @ p.Nv + p.D1 @ d["Nv"] + d["Ddot1"] @ p.Nq1 + p.Ddot1 @ d["Nq1"])
    dKe = d["Ks"] - U**2 * (d["D1"] @ p.Nq1 + p.D1 @ d["Nq1"])
    dLzq = U**2 * (d["B1"] @ p.Nq1 + p.B1 @ d["Nq1"])
    dLzv = U * (d["B1"] @ p.Nv + p.B1 @ d["Nv"])
    pen = _blocks_to_pencil(dMe, dCe, dKe, U * d["C1"], dLzq, dLzv, U * d["A1"],
                            0.0, p.n_w, U, p.blocks)
    return pen.E, pen.L


def project_wake(prims: Primitives, V: np.ndarray, W: np.ndarray, *, tol: float = 1e-8) -> Primitives:
    """Petrov-Galerkin wake reduction of Eq. (35): A1 -> W^H A1 V, B1 -> W^H B1, C1 -> C1 V.

    Parameters
    ----------
    V, W : (n_w, r_w) right and left wake bases with W^H V = I (checked to `tol`).

    Only A1, B1, C1 change; D1, Ddot1, Nq1, Nv and the structure stay in their
    natural coordinates.
    """
    V, W = np.asarray(V), np.asarray(W)
    if V.ndim != 2 or V.shape[0] != prims.n_w or W.shape != V.shape:
        raise AnalysisInputError(f"wake bases V {V.shape}, W {W.shape} must both be ({prims.n_w}, r_w)")
    err = np.max(np.abs(W.conj().T @ V - np.eye(V.shape[1]))) if V.shape[1] else 0.0
    if err > tol:
        raise AnalysisInputError(f"wake bases are not biorthogonal: max|W^H V - I| = {err:.3e} > {tol:g}")
    Wh = W.conj().T
    return dataclasses.replace(prims, A1=Wh @ prims.A1 @ V, B1=Wh @ prims.B1, C1=prims.C1 @ V)


def truncate_structure(prims: Primitives, keep: Sequence[int] | None = None, *,
                       r_s: int | None = None, retain: Sequence[str] = ()) -> Primitives:
    """Keep a subset of the structural coordinates (Galerkin truncation in modal coordinates).

    Either pass `keep` (indices into q, in the order to keep) or `r_s`: the
    first r_s coordinates that belong to none of the named partitions in
    `retain`, followed by all coordinates of those partitions (e.g. the first
    r_s elastic modes plus the hinges, retain=("J12", "J23")). Partitions are
    re-indexed to the kept coordinates; coordinates dropped leave them.
    """
    n_q = prims.n_q
    if (keep is None) == (r_s is None):
        raise AnalysisInputError("truncate_structure: give exactly one of keep or r_s")
    if keep is None:
        held = []
        for name in retain:
            if name not in prims.partitions:
                raise AnalysisInputError(f"retain names unknown partition {name!r}")
            held.extend(prims.partitions[name].tolist())
        free = [i for i in range(n_q) if i not in set(held)]
        if not 0 <= r_s <= len(free):
            raise AnalysisInputError(f"r_s={r_s} outside 0..{len(free)} (free coordinates)")
        keep = free[:r_s] + held
    keep = np.asarray(keep, dtype=int).ravel()
    if keep.size == 0 or keep.min() < 0 or keep.max() >= n_q or np.unique(keep).size != keep.size:
        raise AnalysisInputError(f"keep must be distinct indices in 0..{n_q - 1}, got {keep.tolist()}")
    new_of_old = {int(o): k for k, o in enumerate(keep)}
    parts = {name: np.array([new_of_old[int(i)] for i in idx if int(i) in new_of_old], dtype=int)
             for name, idx in prims.partitions.items()}
    p = prims
    sq = np.ix_(keep, keep)
    return dataclasses.replace(
        p, C1=p.C1[keep], D1=p.D1[keep], Ddot1=p.Ddot1[keep], Nq1=p.Nq1[:, keep],
        Nv=p.Nv[:, keep], Ms=p.Ms[sq], Cs=p.Cs[sq], Ks=p.Ks[sq], partitions=parts)
