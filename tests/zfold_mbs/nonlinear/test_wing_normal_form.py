"""The 26-state nonlinear wing model and its 1:2 normal form (Eq. 40-44, 47-49, 53b).

References: the truncation order of the cubic parameterization (Eq. 41b residual O(|zeta|^4),
reconstruction error relative O(|z|^3)), the structure of the hinge term (Eq. 53b, exact for
a cubic law), the exact Exudyn pose map (observation matrix).

The scheduling point is an input (a 1:2 double-Hopf point of the baseline card located by
Newton on Eq. 38 in the direct descriptor, rounded); the L and H eigenvalues are found on
the pencil near the frequencies 0.1366 and 0.2732 omega0.
"""
from math import factorial
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.nonlinear import WingPoint, invariants, wing_normal_form, wing_point_model
from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES
from zfold_mbs.nonlinear.reconstruction import reconstruct
from analyses.normal_form import DOUBLE_HOPF_TERMS

MODELS = Path(__file__).resolve().parents[3] / "models"
POINT = WingPoint(offset=-0.29226, fold_deg=15.036, vstar=1.96210)


def _pair(model, ratio):
    ev = np.linalg.eigvals(np.linalg.solve(model.E, model.L))
    return ev[np.argmin(np.abs(ev - 1j * ratio * model.omega0))]


@pytest.fixture(scope="module")
def model():
    return wing_point_model(load_card(MODELS / "zfold_baseline.toml"), POINT, beta=0.25)


@pytest.fixture(scope="module")
def eigs(model):
    return _pair(model, 0.1366), _pair(model, 0.2732)


@pytest.fixture(scope="module")
def wnf(model, eigs):
    return wing_normal_form(model, *eigs)


def test_point_is_near_double_hopf(model, eigs):
    # input check: both pairs within 1e-5 omega0 of neutrality and of 1:2 (the rounded point)
    lL, lH = (lam / model.omega0 for lam in eigs)
    assert abs(lL.real) < 1e-5 and abs(lH.real) < 1e-5
    assert abs(lH.imag - 2 * lL.imag) < 1e-4


def test_tip_twist_observation_matches_exact_pose(model):
    # C[0] q is the linearized rotation of the B3 tip about its beam axis; the exact Lie-group
    # pose at amplitude s differs by O(s^2): central difference of the exact twist vs C[0]
    sm = model.coupled.structure
    tip = sm.stations.stations(sm.card.n_components - 1)[-1]
    rng = np.random.default_rng(5)
    q = rng.standard_normal(sm.n_q)
    s = 1e-5

    def twist(qq):
        _, frames = sm.poses(qq)
        R = frames[tip] @ sm.stations.R0[tip].T
        w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2
        return w @ sm.stations.R0[tip][:, 1]

    fd = (twist(s * q) - twist(-s * q)) / (2 * s)
    assert fd == pytest.approx(model.C[0, : sm.n_q] @ q, rel=1e-7)


def test_invariance_residual_falls_like_zeta4(wnf):
    z0 = wnf.rho_work * np.array([0.15, 0.15, 0.05, 0.05])
    eps = np.array([0.25, 0.5, 1.0, 2.0])
    res = [np.linalg.norm(wnf.normal_form.invariance_residual(e * z0)) for e in eps]
    slope = np.polyfit(np.log(eps), np.log(res), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.1)


def test_beta_changes_cubic_not_quadratic_eq53b(model, eigs, wnf):
    # the hinge law is cubic (Eq. 53a): c, d are unchanged bit for bit; each cubic coefficient moves
    # by exactly the Eq. (53b) channel (w_j^H b_theta) * (3! / m!) prod (l_theta v_i)^m_i * beta kbar3,
    # scaled by rho^2 / omega0 (Eq. 43), since F3 enters N_3 only through w_j^H F3(V z, V z, V z)
    nf0 = wing_normal_form(model.with_beta(0.0), *eigs, rho=wnf.rho_work)
    nf1 = wing_normal_form(model.with_beta(1.5), *eigs, rho=wnf.rho_work)
    for k in ("c", "d"):
        assert nf1.coefficients[k] == nf0.coefficients[k] == wnf.coefficients[k]
    man = wnf.normal_form.manifold
    rf = model.restoring
    nq = model.n_q
    changed = 0
    for k in ("a_LL", "a_LH", "a_HL", "a_HH"):
        j, m = DOUBLE_HOPF_TERMS[k]
        predicted = 0.0
        for h, i in enumerate(rf.hinge_index):
            u = man.V[i]                       # l_theta v for the four critical vectors
            mono = factorial(3) / np.prod([factorial(e) for e in m]) * np.prod(u ** np.array(m))
            b = np.zeros(model.n)
            b[nq + i] = -1.0                   # the hinge torque enters the momentum row of theta
            predicted += np.conj(man.W[:, j]) @ b * mono * 1.5 * rf.hinge_cubic[h]
        predicted *= wnf.rho_work**2 / model.omega0
        delta = nf1.coefficients[k] - nf0.coefficients[k]
        assert delta == pytest.approx(predicted, rel=1e-6, abs=1e-13 * abs(nf0.coefficients[k]))
        changed += abs(delta) > 0
    assert changed == 4


def test_invariants_do_not_depend_on_rho(model, eigs, wnf):
    other = wing_normal_form(model, *eigs, rho=3.7 * wnf.rho_work)
    a, b = invariants(wnf.coefficients), invariants(other.coefficients)
    for k in a:
        assert a[k] == pytest.approx(b[k], rel=1e-10)
    assert set(wnf.coefficients) == set(COEFFICIENT_NAMES)


def test_reconstruction_at_p0(wnf):
    # Eq. (49) over a 20-period record. K is invariant to O(|z|^4) and N exact to O(|z|^4) on it,
    # so the relative observation error is O(|z|^3): halving z0 must divide e2 by ~8 (observed
    # order 3 +/- 0.3); at the working amplitude the error must stay below the paper's P0 level
    # (0.065 %, Table 6) -- measured 0.003 % on the 60-period record.
    z0 = (0.15, 0.05)
    full = reconstruct(wnf, z0, periods=20, samples=534)
    half = reconstruct(wnf, (0.075, 0.025), periods=20, samples=534)
    order = np.log2(full.e2_percent / half.e2_percent)
    assert np.all(np.abs(order - 3.0) < 0.3)
    assert np.all(full.e2_percent < 0.065)
    assert full.y26.shape == (3, 534)


def test_unfolded_normal_form_error_is_first_order_in_parameters(model, eigs, wnf):
    # P0's normal form with its linear part moved to the eigenvalues of a neighbour (same K^[3],
    # common wake coordinates, Eq. 35) misses the O(|d mu|) change of the critical eigenvectors
    # and coefficients: halving the parameter step must halve e2 (measured 2.00 for steps of
    # (0.002, +0.5 % V*) and half of it); this is the paper's P_s comparison (Table 6).
    from zfold_mbs.nonlinear.normal_form import unfolded

    card = model.coupled.card
    errs = []
    for f in (1.0, 0.5):
        pt = WingPoint(POINT.offset + 0.002 * f, POINT.fold_deg, POINT.vstar * (1 + 0.005 * f))
        ms = wing_point_model(card, pt, beta=0.25, restoring=model.restoring, wake_basis=model.coupled.wake_basis)
        ev = np.linalg.eigvals(np.linalg.solve(ms.E, ms.L))
        lam = [ev[np.argmin(np.abs(ev - e))] for e in eigs]
        u = unfolded(wnf, ms, *lam)
        assert u.normal_form.eigenvalues == pytest.approx(tuple(lam), rel=1e-14)
        errs.append(reconstruct(u, (0.15, 0.05), periods=20, samples=534).e2_percent)
    order = np.log2(errs[0] / errs[1])
    assert np.all(np.abs(order - 1.0) < 0.1)
