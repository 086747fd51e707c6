"""Polar quotient dynamics of the 1:2 double-Hopf normal form (Eq. 46).

With z_L = r_L e^{i theta_L}, z_H = r_H e^{i theta_H} and the resonant phase
psi = theta_H - 2 theta_L, Eq. (44a-b) reduces to the three-dimensional field

    r_L' = r_L [beta_L + Re a_LL r_L^2 + Re a_LH r_H^2 + r_H Re(c e^{i psi})]        (46a)
    r_H' = r_H [beta_H + Re a_HL r_L^2 + Re a_HH r_H^2] + r_L^2 Re(d e^{-i psi})      (46b)
    psi' = delta + nu_L r_L^2 + nu_H r_H^2 + (r_L^2 / r_H) Im(d e^{-i psi})
           - 2 r_H Im(c e^{i psi}),   nu_L = Im a_HL - 2 Im a_LL,
                                       nu_H = Im a_HH - 2 Im a_LH                     (46c)

in the scaled variables of Eq. (42-43) (' = d/dtau). A rotation z_L -> e^{ia} z_L,
z_H -> e^{ib} z_H shifts psi by b - 2a and multiplies c by e^{i(b-2a)}, d by
e^{-i(b-2a)}, so c e^{i psi} and d e^{-i psi} (and the field) are unchanged.
psi is undefined at r_H = 0: there the Cartesian Eq. (44) applies.
"""
from __future__ import annotations

import numpy as np

from analyses.errors import AnalysisInputError

__all__ = ["polar_quotient"]


def polar_quotient(coefficients: dict, beta_L: float, beta_H: float, delta: float,
                   r_L, r_H, psi):
    """(r_L', r_H', psi') of Eq. (46).

    Parameters
    ----------
    coefficients : {"a_LL", "a_LH", "a_HL", "a_HH"[, "c", "d"]} scaled complex
        coefficients of Eq. (44); missing c, d (non-resonant form) count as 0.
    beta_L, beta_H : scaled growth rates Re(lam)/omega0.
    delta : scaled detuning (omega_H - 2 omega_L)/omega0.
    r_L, r_H, psi : amplitudes (>= 0, r_H > 0) and resonant phase [rad];
        arrays broadcast together.

    Returns
    -------
    r_L', r_H', psi' : arrays of the broadcast shape (d/dtau).
    """
    missing = {"a_LL", "a_LH", "a_HL", "a_HH"} - set(coefficients)
    if missing:
        raise AnalysisInputError(f"coefficients lack {sorted(missing)}")
    r_L, r_H, psi = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (r_L, r_H, psi)))
    if np.any(r_H <= 0) or np.any(r_L < 0):
        raise AnalysisInputError("polar quotient needs r_H > 0 and r_L >= 0 "
                                 "(use the Cartesian Eq. 44 at r_H = 0)")
    c = complex(coefficients.get("c", 0.0))
    d = complex(coefficients.get("d", 0.0))
    aLL, aLH, aHL, aHH = (complex(coefficients[k]) for k in ("a_LL", "a_LH", "a_HL", "a_HH"))
    ce = c * np.exp(1j * psi)
    de = d * np.exp(-1j * psi)
    rL2, rH2 = r_L**2, r_H**2
    drL = r_L * (beta_L + aLL.real * rL2 + aLH.real * rH2 + r_H * ce.real)
    drH = r_H * (beta_H + aHL.real * rL2 + aHH.real * rH2) + rL2 * de.real
    nu_L = aHL.imag - 2 * aLL.imag
    nu_H = aHH.imag - 2 * aLH.imag
    dpsi = delta + nu_L * rL2 + nu_H * rH2 + (rL2 / r_H) * de.imag - 2 * r_H * ce.imag
    return drL, drH, dpsi
