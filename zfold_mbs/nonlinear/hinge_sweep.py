"""The cubic-hinge sweep of the normal form and the Eq. (53b) channels (paper Sec. VII, Eq. 53, Fig. 22).

For beta in ``BETAS`` the 1:2 normal form is recomputed at the same point and rho_work with
the hinge law Q = -(k theta + beta kbar3 theta^3) (Eq. 53a); reported per beta: the six
coefficients, the largest relative magnitude change against beta = 0 [ppm], and the largest
differences of r_L, r_H along the representative trajectory (z(0) = ``Z0`` of the
reconstruction, ``PERIODS`` reference periods).

Eq. (53b) made concrete. The hinge torque of hinge h enters the momentum row of theta_h,
b_h = -e_(n_q + i_h), and l_h(x) = x_(i_h) extracts theta_h. Since F3 enters the cubic
coefficient of monomial m (|m| = 3) in equation j only through w_j^H F3(V z, V z, V z),

    d a_(j,m) / d beta = (rho^2 / omega0) sum_h kbar3_h (w_j^H b_h) (3! / m!) prod_i (l_h v_i)^(m_i)

(``eq53b_channels``; v_i the four critical right vectors, conj pairs included), whereas the
linear channel of the same hinge is

    d lambda_a / d k_h = (w_a^H b_h) l_h(v_a)        (W^H E V = I)

(``linear_channels``): one right-mode factor instead of three. Beside both,
``hinge_energy_shares`` gives the Eq. (34) structural energy share of each hinge in the
critical right vectors v_L, v_H (the weak-hinge-channel measure of Fig. 11): all three say
how little hinge motion the critical modes carry.
"""
from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from analyses.normal_form import DOUBLE_HOPF_TERMS
from analyses.normal_form.periodic import DoubleHopfField
from analyses.orbits import integrate_field
from analyses.participation import energy_shares
from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES, WingNormalForm, wing_normal_form
from zfold_mbs.nonlinear.reconstruction import PERIODS, SAMPLES, Z0

__all__ = ["BETAS", "CUBIC_NAMES", "HingeSweep", "eq53b_channels", "hinge_channels", "hinge_energy_shares",
           "hinge_sweep", "linear_channels"]

BETAS = (0.0, 0.25, 0.762, 1.5)
CUBIC_NAMES = ("a_LL", "a_LH", "a_HL", "a_HH")


def _hinge_vectors(wnf: WingNormalForm):
    model = wnf.model
    rf = model.restoring
    for h, i in enumerate(rf.hinge_index):
        b = np.zeros(model.n)
        b[model.n_q + i] = -1.0
        yield h, int(i), b


def eq53b_channels(wnf: WingNormalForm) -> dict:
    """{name: d coefficient / d beta} of the four cubic coefficients (scaled, Eq. 43), per hinge summed."""
    man = wnf.normal_form.manifold
    rf = wnf.model.restoring
    out = {}
    for k in CUBIC_NAMES:
        j, m = DOUBLE_HOPF_TERMS[k]
        total = 0.0
        for h, i, b in _hinge_vectors(wnf):
            mono = factorial(3) / np.prod([factorial(e) for e in m]) * np.prod(man.V[i] ** np.array(m))
            total += (np.conj(man.W[:, j]) @ b) * mono * rf.hinge_cubic[h]
        out[k] = complex(total * wnf.rho_work**2 / wnf.model.omega0)
    return out


def linear_channels(wnf: WingNormalForm) -> dict:
    """{(branch, hinge label): d lambda / d k_theta [1/s per N m/rad]} for branch L, H."""
    man = wnf.normal_form.manifold
    labels = wnf.model.restoring.labels
    out = {}
    for branch, col in (("L", 0), ("H", 2)):
        for h, i, b in _hinge_vectors(wnf):
            out[(branch, labels[i])] = complex((np.conj(man.W[:, col]) @ b) * man.V[i, col])
    return out


def hinge_energy_shares(wnf: WingNormalForm) -> dict:
    """{(branch, hinge label): Eq. (34) energy share [-]} of each hinge block in v_L, v_H (q part)."""
    man = wnf.normal_form.manifold
    model = wnf.model
    sm = model.coupled.structure
    labels = model.restoring.labels
    block_of = {int(ix[0]): name for name, ix in sm.block_indices.items() if len(ix) == 1}
    out = {}
    for branch, col in (("L", 0), ("H", 2)):
        shares = energy_shares(man.V[: model.n_q, col], sm.block_stiffness).as_dict()
        for h, i, _ in _hinge_vectors(wnf):
            out[(branch, labels[i])] = float(shares[block_of[i]])
    return out


def hinge_channels(wnf: WingNormalForm) -> list:
    """Rows {branch, hinge, energy_share, dlambda_dk [re, im]} and the per-beta cubic channels: the
    linear and cubic hinge channels of Eq. (53b) beside the hinge energy share (Fig. 11)."""
    lin, share = linear_channels(wnf), hinge_energy_shares(wnf)
    return [{"branch": b, "hinge": h, "energy_share": share[(b, h)], "dlambda_dk": [float(v.real), float(v.imag)]}
            for (b, h), v in lin.items()]


def _trajectory(wnf: WingNormalForm, coefficients: dict, tau: np.ndarray) -> np.ndarray:
    lL, lH = wnf.normal_form.scaled_eigenvalues
    f = DoubleHopfField(lL, lH, coefficients)
    z0 = np.array(Z0, dtype=complex)
    # the differences are ~1e-12: integrate 100x tighter than the default (rtol 1e-11)
    return np.abs(integrate_field(f, z0, (tau[0], tau[-1]), tau, rtol=1e-13, atol=1e-15).x)


@dataclass(frozen=True, eq=False)
class HingeSweep:
    """rows: [{beta, coefficients, max_coefficient_change_ppm, max_dr_L, max_dr_H, eq53b_predicted_change}];
    tau (m,) and r {beta: (m, 2) (r_L, r_H)} along the representative trajectory."""

    rows: list
    tau: np.ndarray
    r: dict


def hinge_sweep(wnf: WingNormalForm, betas=BETAS) -> HingeSweep:
    """The sweep of the module docstring."""
    model = wnf.model
    lam = wnf.normal_form.eigenvalues
    tau = np.linspace(0.0, PERIODS * 2 * np.pi, SAMPLES)
    rows, base, r0, traj = [], None, None, {}
    for beta in betas:
        coef = wing_normal_form(model.with_beta(beta), *lam, rho=wnf.rho_work).coefficients
        r = _trajectory(wnf, coef, tau)
        traj[float(beta)] = r
        if base is None:
            base, r0, beta0 = coef, r, beta
        change = max(abs(abs(coef[k]) - abs(base[k])) / abs(base[k]) for k in COEFFICIENT_NAMES)
        rows.append({"beta": float(beta),
                     "coefficients": {k: [float(coef[k].real), float(coef[k].imag)] for k in COEFFICIENT_NAMES},
                     "max_coefficient_change_ppm": 1e6 * float(change),
                     "max_dr_L": float(np.max(np.abs(r[:, 0] - r0[:, 0]))),
                     "max_dr_H": float(np.max(np.abs(r[:, 1] - r0[:, 1])))})
    slope = eq53b_channels(wnf)
    for row in rows:
        row["eq53b_predicted_change"] = {k: [float(((row["beta"] - beta0) * slope[k]).real),
                                             float(((row["beta"] - beta0) * slope[k]).imag)] for k in CUBIC_NAMES}
    return HingeSweep(rows, tau, traj)
