"""Normal-form reconstruction against the 26-state model (paper Sec. VI A, Eq. 46-49, 83, Table 6).

Both integrations start from the same mapped state (Eq. 48),

    x_26(0) = K^[3](rho_work z(0)),

the normal form z' = N_hat(z) (d/dtau, tau = omega0 t, Eq. 44) is returned to
the physical coordinates by the same map (Eq. 47, 83),

    x_NF(t) = K^[3](rho_work z(omega0 t)),   y_NF = C x_NF,

and the observations y = C x (B3 tip twist, theta12, theta23) are compared
on exactly the same sample times by (Eq. 49)

    e_2 = 100 |y_26 - y_NF|_2 / |y_26|_2  [%],   e_inf = max_k |y_26,k - y_NF,k|  [deg].

Integration: the 26-state ODE x' = E^-1 (L x + F2 + F3) and the normal form
(real and imaginary parts of z_L, z_H) with DOP853 at rtol 1e-11 (the
fastest eigenvalue of the pencil is ~ -600 1/s, a few thousand steps), so
the integration error (~1e-10 relative) is far below the reported
differences. The default record is ``PERIODS`` reference periods 2 pi / omega0
sampled at ``SAMPLES`` = 1601 times (the paper's count; it does not state its
duration).

Quotient (Eq. 46, Figs. 16-17): r_L = |z_L|, r_H = |z_H|,
psi = arg z_H - 2 arg z_L along the normal-form trajectory.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from zfold_mbs.errors import InputError, SolverError
from zfold_mbs.nonlinear.model import OBSERVATIONS
from zfold_mbs.nonlinear.normal_form import WingNormalForm

__all__ = ["PERIODS", "Reconstruction", "SAMPLES", "Z0", "reconstruct"]

SAMPLES = 1601
#: record length in reference periods 2 pi / omega0 (about 9 L and 18 H cycles)
PERIODS = 60
#: default initial normal-form state (z_L, z_H): the paper's trajectories start near r_L = 0.15
Z0 = (0.15 + 0.0j, 0.05 + 0.0j)
RTOL = 1e-11


@dataclass(frozen=True, eq=False)
class Reconstruction:
    """One reconstruction check.

    Attributes
    ----------
    times : (m,) [s]
    y26, ynf : (3, m) observations [rad], rows ``OBSERVATIONS``
    z : (m, 2) complex normal-form coordinates (z_L, z_H)
    e2_percent : (3,)  Eq. (49)
    einf_deg : (3,)    Eq. (49)
    """

    times: np.ndarray
    y26: np.ndarray
    ynf: np.ndarray
    z: np.ndarray
    e2_percent: np.ndarray
    einf_deg: np.ndarray

    @property
    def quotient(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r_L, r_H, psi) along the normal-form trajectory (Eq. 46), psi wrapped to (-pi, pi]."""
        zL, zH = self.z[:, 0], self.z[:, 1]
        psi = np.angle(zH * np.conj(zL) ** 2)
        return np.abs(zL), np.abs(zH), psi

    def rows(self) -> list[dict]:
        """[{observation, e2_percent, einf_deg}] in ``OBSERVATIONS`` order."""
        return [{"observation": name, "e2_percent": float(e2), "einf_deg": float(ei)}
                for name, e2, ei in zip(OBSERVATIONS, self.e2_percent, self.einf_deg)]


def _zeta4(zL, zH):
    return np.stack([zL, np.conj(zL), zH, np.conj(zH)], axis=-1)


def reconstruct(wnf: WingNormalForm, z0=Z0, *, periods: float = PERIODS, samples: int = SAMPLES,
                rtol: float = RTOL) -> Reconstruction:
    """Integrate the 26-state model and the normal form from x(0) = K(rho z0) (Eq. 47-49).

    Parameters
    ----------
    wnf : WingNormalForm
    z0 : (z_L, z_H) scaled initial normal-form state
    periods : record length in reference periods 2 pi / omega0
    samples : number of sample times (including t = 0)
    """
    if samples < 2 or not (np.isfinite(periods) and periods > 0):
        raise InputError(f"samples must be >= 2 and periods > 0, got {samples}, {periods}")
    model, nf = wnf.model, wnf.normal_form
    w0 = model.omega0
    t = np.linspace(0.0, periods * 2 * np.pi / w0, int(samples))
    zL0, zH0 = (complex(v) for v in z0)
    x0 = np.real(nf.reconstruct(_zeta4(zL0, zH0)))

    f, jac = model.vector_field()
    scale = max(np.abs(x0).max(), 1e-300)
    sol = solve_ivp(f, (t[0], t[-1]), x0, method="DOP853", t_eval=t, rtol=rtol, atol=rtol * scale)
    if not sol.success:
        raise SolverError(f"26-state integration failed: {sol.message}")
    x26 = sol.y

    def g(tau, u):
        z = _zeta4(u[0] + 1j * u[1], u[2] + 1j * u[3])
        dz = nf.N_hat(z)
        return [dz[0].real, dz[0].imag, dz[2].real, dz[2].imag]

    u0 = [zL0.real, zL0.imag, zH0.real, zH0.imag]
    soln = solve_ivp(g, (0.0, w0 * t[-1]), u0, method="DOP853", t_eval=w0 * t, rtol=rtol,
                     atol=rtol * max(abs(zL0), abs(zH0), 1e-300))
    if not soln.success:
        raise SolverError(f"normal-form integration failed: {soln.message}")
    z = np.column_stack([soln.y[0] + 1j * soln.y[1], soln.y[2] + 1j * soln.y[3]])
    xnf = np.real(nf.reconstruct(_zeta4(z[:, 0], z[:, 1]))).T
    y26, ynf = model.C @ x26, model.C @ xnf
    diff = y26 - ynf
    e2 = 100.0 * np.linalg.norm(diff, axis=1) / np.linalg.norm(y26, axis=1)
    einf = np.degrees(np.abs(diff).max(axis=1))
    return Reconstruction(times=t, y26=y26, ynf=ynf, z=z, e2_percent=e2, einf_deg=einf)
