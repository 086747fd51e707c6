"""Reachable unfolding of the 1:2 double-Hopf point (paper Eq. 45, Eq. 80, Fig. 15).

U(mu) = [beta_L_hat, beta_H_hat, delta_hat] with beta_hat = beta / omega_0 and
delta_hat = (omega_H - 2 omega_L) / omega_0, over mu = (eps_A, phi [rad], V*).
Its Jacobian J_U comes from the local chart's Eq. (37) actions
(``local_chart.ChartDescriptor.jacobian``); the singular values are reported
raw and with the columns scaled by the local box half-widths
(0.05, 2.5 deg, 0.05) (``analyses.continuation.unfolding_singular_values``).
The paper does not state the V* width or the units of its raw Jacobian, so
only the scaled spectrum's shape (full rank, anisotropy) compares directly.

Fig. 15(b)'s parameter samples are the chart stencil of the box around the point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from analyses.continuation import unfolding_singular_values
from zfold_mbs.bifurcation.resonant import BOX_WIDTHS

__all__ = ["Unfolding", "unfolding"]


@dataclass(frozen=True)
class Unfolding:
    """J_U (3, 3) [per eps_A, per rad, per unit V*], raw/scaled singular values and conditions,
    the box half-widths and the parameter samples (k, 2) = (eps_A, phi [rad])."""

    jacobian: np.ndarray
    raw: np.ndarray
    scaled: np.ndarray
    condition_raw: float
    condition_scaled: float
    widths: np.ndarray
    samples: np.ndarray

    def to_dict(self) -> dict:
        return {"jacobian": self.jacobian.tolist(), "columns": ["offset", "fold_rad", "vstar"],
                "rows": ["beta_L/omega0", "beta_H/omega0", "detuning"],
                "singular_values_raw": self.raw.tolist(), "singular_values_scaled": self.scaled.tolist(),
                "condition_raw": self.condition_raw, "condition_scaled": self.condition_scaled,
                "box": {"offset": float(self.widths[0]), "fold_deg": math.degrees(self.widths[1]),
                        "vstar": float(self.widths[2])},
                "samples": [{"offset": float(e), "fold_deg": math.degrees(f)} for e, f in self.samples]}


def unfolding(jacobian, samples, widths=BOX_WIDTHS) -> Unfolding:
    """Singular values of the unfolding Jacobian (3, 3) of Eq. (45) raw and box-scaled."""
    J = np.asarray(jacobian, dtype=float)
    w = np.asarray(widths, dtype=float)
    s = unfolding_singular_values(J, w)
    return Unfolding(J, s.raw, s.scaled, s.condition_raw, s.condition_scaled, w, np.asarray(samples, float))
