"""Steady vortex-lattice solve of a rigid lattice at an angle of attack (Eq. 14a, 71).

Freestream ``U_inf = U (cos a, 0, sin a)``. The bound rings satisfy no
penetration at the collocation points, ``K Gamma = -n . U_inf``, with the
steady wake attached to every trailing-edge ring segment as either

* semi-infinite trailing legs (``wake_length=None``, the horseshoe limit), or
* one closed strip of length ``wake_length`` per spanwise strip (a flat wake
  of equal-circulation rows closed by a starting vortex: exactly the steady
  state of the linear model in :mod:`aero.linear`, whose rows all carry the
  trailing-edge circulation at zero frequency).

The wake lies along ``wake_direction`` (default the body x axis, the chord
plane, as in the linear model).

Loads. Panel forces are Kutta-Joukowski forces on the bound (leading) ring
segments with the freestream velocity only,
``F_p = rho (Gamma_p - Gamma_upstream) U_inf x dl_p``: the linear pressure
of Eq. (74) without the rate term. They are normal to ``U_inf`` (chordwise
side segments, whose forces are second order in ``a``, are left out), so
the induced drag comes from a Trefftz-plane analysis of the trailing legs,
``D_i = (rho/2) sum_j Gamma_j w_j s_j`` (``w_j`` the normal wash of the
trailing vortices, as infinite 2-D vortices, at the middle of strip ``j``
projected on the plane normal to the wake; ``phi_upper - phi_lower =
-Gamma`` in the lattice orientation).

Reference area: the planform area projected on the x-y plane
(:attr:`aero.lattice.Lattice.reference_area`, the image included when
mirrored); ``lift_N`` and ``CDi`` likewise include the image half.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from aero.errors import AeroInputError
from aero.influence import bound_influence, horseshoe_wake_influence, wake_influence
from aero.lattice import Lattice, reflect

__all__ = ["SteadyResult", "steady_matrix", "solve_steady"]


@dataclass(frozen=True, eq=False)
class SteadyResult:
    """Steady lattice solution.

    Attributes
    ----------
    alpha : float [rad]
    speed : float [m/s]
    density : float [kg/m^3]
    reference_area : float [m^2]
    circulation : (P,) array [m^2/s]
        Ring circulation (right-handed about the panel normal).
    panel_forces : (P, 3) array [N]
    panel_normal_force : (P,) array [N]
        ``n_p . F_p`` (= ``A_p Delta p_p``, Eq. 15).
    CL, CDi : float
        Lift and induced-drag coefficients on ``reference_area``.
    lift_N, induced_drag_N : float [N]
        Image half included when mirrored.
    span_stations_m : (S,) array [m]
        ``y`` of each strip's force-point midline (real half only).
    section_cl : (S,) array
        Strip lift / (dynamic pressure x strip area).
    """

    alpha: float
    speed: float
    density: float
    reference_area: float
    circulation: np.ndarray
    panel_forces: np.ndarray
    panel_normal_force: np.ndarray
    CL: float
    CDi: float
    lift_N: float
    induced_drag_N: float
    span_stations_m: np.ndarray
    section_cl: np.ndarray


def _check_positive(name, value):
    if not np.isfinite(value) or value <= 0.0:
        raise AeroInputError(f"{name} must be > 0, got {value!r}")


def steady_matrix(lattice: Lattice, wake_length: float | None = None, wake_direction=(1.0, 0.0, 0.0)) -> np.ndarray:
    """Steady influence matrix: bound rings plus the attached steady wake.

    Parameters
    ----------
    lattice : Lattice
    wake_length : float [m] or None
        Closed flat wake strip length, or None for semi-infinite legs.
    wake_direction : (3,) array

    Returns
    -------
    (P, P) array [m/s per m^2/s]
    """
    K = bound_influence(lattice)
    d = np.asarray(wake_direction, dtype=float)
    if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0.0:
        raise AeroInputError(f"wake_direction must be a finite non-zero 3-vector, got {wake_direction!r}")
    d = d / np.linalg.norm(d)
    if wake_length is None:
        Kw = horseshoe_wake_influence(lattice, d)
    else:
        _check_positive("wake_length", wake_length)
        grids = tuple(lattice.trailing_edge_vertices(s)[None] + np.array([0.0, wake_length])[:, None, None] * d
                      for s in range(lattice.n_surfaces))
        Kw = wake_influence(lattice, grids)[:, 0, :]
    np.add.at(K.T, lattice.trailing_edge_panels, Kw.T)
    return K


def _trefftz_drag(lattice, gamma_te, d, density):
    """Induced drag [N] of the trailing vortices (both halves when mirrored)."""
    # basis of the Trefftz plane (normal to d)
    e1 = np.cross(d, [0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.cross(d, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    pts, strength, mids, nus, widths, gam = [], [], [], [], [], []
    for s in range(lattice.n_surfaces):
        te = lattice.trailing_edge_vertices(s)
        g = gamma_te[lattice.strip_offsets[s]:lattice.strip_offsets[s + 1]]
        yz = np.stack([te @ e1, te @ e2], axis=1)
        # vertex k carries +Gamma_k (inboard leg of strip k) - Gamma_{k-1} (outboard leg of strip k-1)
        pts.append(yz)
        strength.append(np.concatenate([g, [0.0]]) - np.concatenate([[0.0], g]))
        t = yz[1:] - yz[:-1]
        w = np.linalg.norm(t, axis=1)
        mids.append(0.5 * (yz[1:] + yz[:-1]))
        nus.append(np.stack([-t[:, 1], t[:, 0]], axis=1) / w[:, None])  # d x t in (e1, e2) coordinates
        widths.append(w)
        gam.append(g)
    P, G = np.vstack(pts), np.concatenate(strength)
    if lattice.mirror:
        # image vortices: reflected positions, opposite axial vorticity
        img = reflect(np.concatenate([lattice.trailing_edge_vertices(s) for s in range(lattice.n_surfaces)]))
        P = np.vstack([P, np.stack([img @ e1, img @ e2], axis=1)])
        G = np.concatenate([G, -G])
    M, Nu, W, Gm = np.vstack(mids), np.vstack(nus), np.concatenate(widths), np.concatenate(gam)
    r = M[:, None, :] - P[None, :, :]
    r2 = (r ** 2).sum(axis=2)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(r2 > 1e-24 * W.max() ** 2, G[None, :] / (2 * np.pi * r2), 0.0)
    vel = np.stack([-(k * r[..., 1]).sum(axis=1), (k * r[..., 0]).sum(axis=1)], axis=1)  # d x r
    wn = (vel * Nu).sum(axis=1)
    drag = 0.5 * density * float(np.sum(Gm * wn * W))
    return drag * (2.0 if lattice.mirror else 1.0)


def solve_steady(lattice: Lattice, alpha: float, speed: float = 1.0, density: float = 1.225,
                 wake_length: float | None = None, wake_direction=(1.0, 0.0, 0.0)) -> SteadyResult:
    """Solve the steady lattice at angle of attack ``alpha``.

    Parameters
    ----------
    lattice : Lattice
    alpha : float [rad]
        Angle of attack, freestream ``speed * (cos a, 0, sin a)``.
    speed : float [m/s], > 0
    density : float [kg/m^3], > 0
    wake_length : float [m] or None
        None: semi-infinite trailing legs; else a closed flat wake strip.
    wake_direction : (3,) array
        Steady wake direction, default +x (chord plane).

    Returns
    -------
    SteadyResult
    """
    if not np.isfinite(alpha):
        raise AeroInputError(f"alpha must be finite, got {alpha!r}")
    _check_positive("speed", speed)
    _check_positive("density", density)
    d = np.asarray(wake_direction, dtype=float)
    K = steady_matrix(lattice, wake_length, d)
    d = d / np.linalg.norm(d)
    u_inf = speed * np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    gamma = sla.solve(K, -lattice.normals @ u_inf)
    up = lattice.upstream_panel
    net = gamma - np.where(up >= 0, gamma[np.maximum(up, 0)], 0.0)
    forces = density * net[:, None] * np.cross(u_inf, lattice.bound_vectors)
    e_lift = np.array([-np.sin(alpha), 0.0, np.cos(alpha)])
    q = 0.5 * density * speed ** 2
    S = lattice.reference_area
    factor = 2.0 if lattice.mirror else 1.0
    lift = factor * float((forces @ e_lift).sum())
    drag = _trefftz_drag(lattice, gamma[lattice.trailing_edge_panels], d, density)
    strip = lattice.strip_of_panel
    n_s = lattice.n_strips
    strip_lift = np.bincount(strip, weights=forces @ e_lift, minlength=n_s)
    strip_area = np.bincount(strip, weights=lattice.areas, minlength=n_s)
    y = np.bincount(strip, weights=lattice.force_points[:, 1], minlength=n_s) / np.bincount(strip, minlength=n_s)
    return SteadyResult(
        alpha=float(alpha), speed=float(speed), density=float(density), reference_area=S,
        circulation=gamma, panel_forces=forces, panel_normal_force=(forces * lattice.normals).sum(axis=1),
        CL=lift / (q * S), CDi=drag / (q * S), lift_N=lift, induced_drag_N=drag,
        span_stations_m=y, section_cl=strip_lift / (q * strip_area))
