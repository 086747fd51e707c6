"""Full-order linearization of the Exudyn structure about its reference configuration.

``ComputeLinearizedSystem`` gives M, K, D in Exudyn's tangent coordinates
(Lie-group nodes: du global, dtheta node-local) and the constraint Jacobian
of the root clamp and the hinge joints. Natural frequencies are those of the
constrained system: K and M projected onto the constraint nullspace N (an
orthonormal basis without physical meaning). About the unloaded reference
the multipliers vanish, so the constraints add no geometric stiffness.

Also the exact nonlinear map from a full-order tangent vector to Exudyn
coordinates (``set_tangent_state``), for finite-difference checks of every
linearization built on top (attachment, loads).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from scipy.spatial.transform import Rotation

import exudyn as exu

from zfold_mbs.errors import InputError
from zfold_mbs.structure.builder import Structure

__all__ = ["FullOrderSystem", "linearize", "natural_frequencies", "set_tangent_state", "tangent_residual"]


@dataclass(frozen=True)
class FullOrderSystem:
    """Linearized full-order structure (M q'' + D q' + K q = f), tangent coordinates.

    Attributes
    ----------
    M, K, D : (n, n)      mass [kg, kg m, kg m^2], stiffness, damping
    C : (n_c, n)          constraint Jacobian (clamp and hinges)
    N : (n, n_f)          orthonormal basis of the constraint nullspace, C N = 0
    frequencies_hz : (n_f,)   natural frequencies of the constrained system, ascending
    """

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    C: np.ndarray
    N: np.ndarray
    frequencies_hz: np.ndarray


def natural_frequencies(M: np.ndarray, K: np.ndarray, N: np.ndarray | None = None) -> np.ndarray:
    """Natural frequencies [Hz] of (K, M), optionally projected onto columns N; ascending."""
    if N is not None:
        M, K = N.T @ M @ N, N.T @ K @ N
    lam = sla.eigh(0.5 * (K + K.T), 0.5 * (M + M.T), eigvals_only=True)
    return np.sqrt(np.abs(lam)) * np.sign(lam) / (2.0 * np.pi)


def linearize(structure: Structure) -> FullOrderSystem:
    """Linearize ``structure`` about its reference configuration.

    Lie-group flavour: tangent coordinates (du global, dtheta node-local). The
    Euler-parameter flavour also works (plain coordinates, the normalization of
    each node's parameters becomes a constraint); its frequencies are the same.
    """
    M, K, D, C, N = structure.mbs.ComputeLinearizedSystem(
        projectIntoConstraintNullspace=False, returnConstraintJacobian=True, returnConstraintNullspace=True
    )
    # Exudyn returns C as (n, n_c) and the nullspace as rows (n_f, n)
    C = np.asarray(C).T
    N = np.asarray(N).T
    M, K, D = (np.asarray(a) for a in (M, K, D))
    return FullOrderSystem(M=M, K=K, D=D, C=C, N=N, frequencies_hz=natural_frequencies(M, K, N))


def _node_coordinates(structure: Structure, x: np.ndarray) -> np.ndarray:
    """Exudyn ODE2 coordinates of the Lie-group nodes for tangent vector x (exact map)."""
    coords = np.zeros(structure.n_ode2)
    for i, (n, R) in enumerate(zip(structure.nodes, structure.node_frames)):
        j = structure.ode2_index[i]
        coords[j : j + 3] = x[j : j + 3]
        ref = Rotation.from_matrix(R).as_rotvec()
        new = Rotation.from_matrix(R @ Rotation.from_rotvec(x[j + 3 : j + 6]).as_matrix()).as_rotvec()
        # the same rotation on the branch nearest the reference vector (no 2 pi jumps)
        norm = np.linalg.norm(new)
        if norm > 0.0:
            axis = new / norm
            new = min((new + 2.0 * np.pi * n * axis for n in (-1, 0, 1)), key=lambda v: np.linalg.norm(v - ref))
        coords[j + 3 : j + 6] = new - ref
    return coords


def set_tangent_state(
    structure: Structure, x: np.ndarray, configuration=exu.ConfigurationType.Current
) -> tuple[np.ndarray, np.ndarray]:
    """Set Exudyn coordinates from a full-order tangent vector and return the exact station poses.

    The map is exact: station i moves to r0_i + du_i and turns to
    R_ref,i exp(dtheta_i~) (dtheta node-local), i.e. the Lie-group update for
    which ``linearize`` gives M and K.

    Parameters
    ----------
    x : (n_ode2,)    tangent vector [m, rad] (e.g. Phi @ q)

    Returns
    -------
    positions : (n, 3) [m]; frames : (n, 3, 3) section frames

    Exudyn's ``configuration`` (default Current) is left at this state; the
    linearization always uses the Initial (reference) configuration.
    """
    if structure.flavour != "lie":
        raise InputError(f"flavour: set_tangent_state needs the 'lie' node flavour, got {structure.flavour!r}")
    x = np.asarray(x, dtype=float)
    if x.shape != (structure.n_ode2,):
        raise InputError(f"x: expected shape ({structure.n_ode2},), got {x.shape}")
    structure.mbs.systemData.SetODE2Coordinates(list(_node_coordinates(structure, x)), configuration=configuration)
    return structure.node_poses(configuration=configuration)


def tangent_residual(structure: Structure, x: np.ndarray) -> np.ndarray:
    """Exudyn ODE2 right-hand side (generalized forces, conjugate to the tangent coordinates)
    at the state reached by ``set_tangent_state(x)``; constraint forces excluded.

    Returns
    -------
    (n_ode2,) generalized force [N, N m]
    """
    mbs = structure.mbs
    ss = exu.SimulationSettings()
    ss.staticSolver.verboseMode = 0
    ss.show.computationTime = False
    ss.show.statistics = False
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(mbs, ss)
    set_tangent_state(structure, x)
    solver.ComputeODE2RHS(mbs)
    r = np.array(solver.GetSystemResidual())[: solver.GetODE2size()]
    solver.FinalizeSolver(mbs, ss)
    mbs.systemData.SetODE2Coordinates(list(np.zeros(structure.n_ode2)), configuration=exu.ConfigurationType.Current)
    return r
