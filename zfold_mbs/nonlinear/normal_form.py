"""The 1:2 double-Hopf normal form of the wing (paper Sec. V B, Eq. 40-44, Table 5, Fig. 14).

The generic reduction ``analyses.normal_form.double_hopf_normal_form`` is
applied to the 26-state model of ``zfold_mbs.nonlinear.model``: critical
bases V_c, W_c with W_c^H E V_c = I_4 (Eq. 22), the phase rule of
``analyses.normal_form.gauge`` (unit right vectors, largest entry real
positive; with ``reference`` the Eq. 79 rule against preceding pairs), the
cubic parameterization K^[3] and the reduced field N^[3] (Eq. 41, 81-82),
and the scaling of Eq. (42-43) with omega_0 = 2 pi f_0.

Amplitude scale rho_work (Eq. 42)
---------------------------------
The paper states rho_work = 0.0139 for its own eigenvector normalization,
which it does not publish. Here rho_work is the centre amplitude at which
the L mode alone, |z_L| = 1, twists the B3 tip by ``TIP_TWIST_WORK_DEG``
(amplitude of the linear observation y = C V_c zeta, Sec. VI A):

    rho_work = theta_tip / (2 |C_twist v_L|)       (x = v_L zeta_L + conj, |zeta_L| = rho)

so |z| ~ 0.1 .. 0.3 (the paper's trajectories) means tenths of a degree of
tip twist, well inside the weakly nonlinear range of the restoring force
(``zfold_mbs.structure.restoring``: O(1) geometric nonlinearity at ~1 rad).

Gauge-invariant combinations
----------------------------
The resonant cubic coefficients depend on the quadratic homological gauge
(docs/normal-form.md). The report therefore adds

    I1 = (2 a_LL + a_HL) / (c d),   I2 = a_HH / Re(a_LH),   I3 = |c|^2 / Re(a_LH),

which do not depend on the eigenvector scale and phase, on rho_work, or on
the resonant near-identity maps: they compare with the paper's Table 5
whatever gauge either computation used (``invariants``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from analyses.normal_form import DOUBLE_HOPF_TERMS, DoubleHopfNormalForm, double_hopf_normal_form
from zfold_mbs.errors import InputError
from zfold_mbs.nonlinear.model import NonlinearModel

__all__ = ["COEFFICIENT_NAMES", "PAPER_TABLE5", "TIP_TWIST_WORK_DEG", "WingNormalForm", "invariants",
           "unfolded", "wing_normal_form"]

COEFFICIENT_NAMES = ("c", "d", "a_LL", "a_LH", "a_HL", "a_HH")
#: B3 tip twist [deg] at |z_L| = 1 that defines rho_work (module docstring)
TIP_TWIST_WORK_DEG = 1.0
#: the paper's Table 5 (beta = 0.25), dimensionless (Eq. 43); docs/references.md
PAPER_TABLE5 = {
    "c": complex(-9.72256e-6, 8.82713e-7),
    "d": complex(6.56222e-5, 7.00013e-5),
    "a_LL": complex(-1.07156e-4, 2.58105e-4),
    "a_LH": complex(-5.73001e-5, 2.26682e-5),
    "a_HL": complex(-5.63422e-4, 1.54298e-3),
    "a_HH": complex(-6.60319e-5, 1.28463e-4),
}


def invariants(coefficients: dict) -> dict:
    """Gauge-invariant combinations of the 1:2 coefficients (module docstring).

    Returns {"I1": complex, "I2": complex, "I3": float}.
    """
    c, d = complex(coefficients["c"]), complex(coefficients["d"])
    aLL, aLH, aHL, aHH = (complex(coefficients[k]) for k in ("a_LL", "a_LH", "a_HL", "a_HH"))
    return {"I1": (2 * aLL + aHL) / (c * d), "I2": aHH / aLH.real, "I3": abs(c) ** 2 / aLH.real}


@dataclass(frozen=True, eq=False)
class WingNormalForm:
    """Eq. (44a-b) of the wing at one point.

    Attributes
    ----------
    model : NonlinearModel
    normal_form : DoubleHopfNormalForm   (``coefficients`` scaled by Eq. 43 with rho_work)
    rho_work : float                     Eq. (42) amplitude scale
    tip_twist_deg : float                B3 tip twist at |z_L| = 1 that fixed rho_work
    """

    model: NonlinearModel
    normal_form: DoubleHopfNormalForm
    rho_work: float
    tip_twist_deg: float

    @property
    def coefficients(self) -> dict:
        return self.normal_form.coefficients

    @property
    def invariants(self) -> dict:
        return invariants(self.coefficients)

    @property
    def eigenvalues_hat(self) -> dict:
        """{'L', 'H'}: lam / omega0."""
        lL, lH = self.normal_form.scaled_eigenvalues
        return {"L": lL, "H": lH}

    def to_dict(self) -> dict:
        pair = lambda z: [float(np.real(z)), float(np.imag(z))]  # noqa: E731
        inv = self.invariants
        return {
            "beta": self.model.restoring.beta,
            "rho_work": self.rho_work,
            "tip_twist_work_deg": self.tip_twist_deg,
            "omega0_rad_s": self.model.omega0,
            "eigenvalues_hat": {k: pair(v) for k, v in self.eigenvalues_hat.items()},
            "detuning_hat": self.normal_form.detuning,
            "coefficients": {k: pair(self.coefficients[k]) for k in COEFFICIENT_NAMES},
            "invariants": {"I1": pair(inv["I1"]), "I2": pair(inv["I2"]), "I3": float(inv["I3"])},
        }


def _rescaled(nf: DoubleHopfNormalForm, rho: float) -> DoubleHopfNormalForm:
    """The same normal form with amplitude scale rho (Eq. 43: c_hat = c rho^(p-1) / omega0)."""
    coefficients = {}
    for k, value in nf.coefficients.items():
        p = sum(DOUBLE_HOPF_TERMS[k][1])
        coefficients[k] = value * (rho / nf.rho) ** (p - 1)
    return dataclasses.replace(nf, coefficients=coefficients, rho=rho)


def wing_normal_form(model: NonlinearModel, lam_L: complex, lam_H: complex, *,
                     tip_twist_deg: float = TIP_TWIST_WORK_DEG, rho: float | None = None,
                     reference=None) -> WingNormalForm:
    """1:2 normal form (Eq. 44) of the wing model at its point.

    Parameters
    ----------
    model : NonlinearModel
    lam_L, lam_H : eigenvalue guesses of the L and H pairs [1/s] (the nearest pencil
        eigenvalues are used).
    tip_twist_deg : defines rho_work (module docstring), unless ``rho`` is given.
    rho : explicit amplitude scale of Eq. (42).
    reference : ((v_L, w_L), (v_H, w_H)) preceding pairs for the Eq. (79) phase.
    """
    if not (np.isfinite(tip_twist_deg) and tip_twist_deg > 0):
        raise InputError(f"tip_twist_deg: must be > 0, got {tip_twist_deg}")
    nf = double_hopf_normal_form(model.E, model.L, model.F2, model.F3, lam_L, lam_H, resonance="1:2",
                                 rho=1.0, omega0=model.omega0, reference=reference)
    if rho is None:
        v_L = nf.manifold.V[:, 0]
        rho = np.radians(tip_twist_deg) / (2.0 * abs(model.C[0] @ v_L))
    return WingNormalForm(model=model, normal_form=_rescaled(nf, float(rho)), rho_work=float(rho),
                          tip_twist_deg=float(tip_twist_deg))


def unfolded(wnf: WingNormalForm, model: NonlinearModel, lam_L: complex, lam_H: complex) -> WingNormalForm:
    """The normal form of ``wnf`` with its linear part moved to the eigenvalues (lam_L, lam_H) [1/s]
    of another point's ``model`` (the unfolding of Eq. 44-45 at fixed nonlinear coefficients,
    the same K^[3]). Meaningful when ``model`` shares the wake coordinates of ``wnf.model``
    (``wing_point_model(..., wake_basis=...)``)."""
    man = wnf.normal_form.manifold
    lam = np.array([lam_L, np.conj(lam_L), lam_H, np.conj(lam_H)], dtype=complex)
    N = dict(man.N_coeffs)
    for i in range(4):
        m = tuple(int(j == i) for j in range(4))
        vec = np.zeros(4, dtype=complex)
        vec[i] = lam[i]
        N[m] = vec
    new_man = dataclasses.replace(man, lam=lam, N_coeffs=N)
    nf = dataclasses.replace(wnf.normal_form, eigenvalues=(complex(lam_L), complex(lam_H)), manifold=new_man)
    return dataclasses.replace(wnf, model=model, normal_form=nf)
