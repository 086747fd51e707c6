"""Periodic orbits of the wing's normal form, the 26-state check and the Eq. (53b) channels
(Sec. VI B, VII; Eq. 50-53).

References: the closed forms of the two families (Hopf cycle in z_L = 0 with its multipliers,
phase-locked fixed point of Eq. 46 with exp(T eig J_q)) evaluated with the wing's own
coefficients; the exact structure of a cubic hinge law (Eq. 53b); a finite difference of the
pencil eigenvalue for the linear hinge channel. The point is an input: the Eq. (51) analogue
of ``zfold_mbs.nonlinear.orbits`` (Newton on the shifted Eq. 38 in the direct descriptor,
8 digits; beta_H is ~3e-8, so fewer digits would move the high-frequency amplitude).
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from zfold_mbs.card import load_card
from zfold_mbs.nonlinear import WingPoint, wing_normal_form, wing_point_model
from zfold_mbs.nonlinear.hinge_sweep import eq53b_channels, hinge_energy_shares, linear_channels
from zfold_mbs.nonlinear.orbits import TARGET_BETA_L, TARGET_DELTA, check_26_state, wing_orbits

MODELS = Path(__file__).resolve().parents[3] / "models"
POINT = WingPoint(offset=-0.28626907, fold_deg=14.9588639, vstar=1.97406783)


def _pair(model, ratio):
    ev = np.linalg.eigvals(np.linalg.solve(model.E, model.L))
    return ev[np.argmin(np.abs(ev - 1j * ratio * model.omega0))]


@pytest.fixture(scope="module")
def wnf():
    model = wing_point_model(load_card(MODELS / "zfold_baseline.toml"), POINT, beta=0.25)
    return wing_normal_form(model, _pair(model, 0.1368), _pair(model, 0.2742))


@pytest.fixture(scope="module")
def orbits(wnf):
    return wing_orbits(wnf)


def _match(a, b):
    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].max())


def test_point_is_the_declared_unfolding(wnf):
    lL, lH = wnf.normal_form.scaled_eigenvalues
    # 8-digit point: beta_L, delta to 1e-8 omega0 of their targets
    assert abs(lL.real - TARGET_BETA_L) < 1e-8 and abs(wnf.normal_form.detuning - TARGET_DELTA) < 1e-8
    assert lH.real < 0          # Re a_HH > 0 here: the high cycle needs a damped H pair


def test_orbits_match_closed_forms(orbits):
    high, mixed = orbits
    hc, state = high.reference, mixed.reference
    # high: a circle in z_L = 0 of radius sqrt(-beta_H / Re a_HH); multiplier floor: monodromy to
    # the integration tolerance (1e-12) and the amplitude to floor / (1 - rho) (module docstring)
    assert high.orbit.peak_amplitudes[0] == 0.0
    assert abs(high.orbit.peak_amplitudes[1] - hc.r_H) < 1e-6 * hc.r_H
    assert abs(high.orbit.period - hc.period) < 1e-9 * hc.period
    assert _match(high.orbit.multipliers, hc.multipliers) < 1e-7
    # mixed: the phase-locked state of Eq. (46); J_q by central differences (1e-9)
    assert abs(mixed.orbit.period - state.period) < 1e-9 * state.period
    assert abs(mixed.orbit.peak_amplitudes[0] - state.r_L) < 1e-8 * state.r_L
    assert abs(mixed.orbit.peak_amplitudes[1] - state.r_H) < 1e-8 * state.r_H
    assert mixed.orbit.psi_interval < 1e-8
    assert _match(mixed.orbit.multipliers, state.multipliers) < 1e-7
    for o in (high.orbit, mixed.orbit):
        assert o.trivial_distance < 1e-9 and o.residual < 1e-10 and o.closure < 1e-10
    # 1:2 organization: the period ratio is 2 omega_L / theta_L' ... ~2 within the detuning
    assert abs(mixed.orbit.period / high.orbit.period - 2) < 0.01


def test_26_state_closes_on_the_reconstructed_orbit(wnf, orbits):
    # the normal form is exact to O(|zeta|^4) in the invariance equation: the 26-state model started
    # on K(rho z0) leaves the orbit by the relative reconstruction error, which is 3e-5 (e2 at P0,
    # |z| ~ 0.15, docs/nonlinear.md) and falls like |z|^3; 1e-4 bounds it for |z| <= 0.25
    for orb in orbits:
        chk = check_26_state(wnf, orb.orbit, n_periods=2)
        assert chk["closure"] < 1e-4
        assert abs(chk["amplitude_drift"]) < 1e-4 and abs(chk["phase_drift_rad"]) < 1e-4


def test_eq53b_channel_equals_coefficient_change(wnf):
    model = wnf.model
    lam = wnf.normal_form.eigenvalues
    c0 = wing_normal_form(model.with_beta(0.0), *lam, rho=wnf.rho_work).coefficients
    c1 = wing_normal_form(model.with_beta(1.5), *lam, rho=wnf.rho_work).coefficients
    slope = eq53b_channels(wnf)
    for k in ("c", "d"):
        assert c1[k] == c0[k]
    for k, s in slope.items():
        # exact for a cubic law: F3 enters a_(j,m) linearly; rounding of the homological solve ~1e-12
        assert abs((c1[k] - c0[k]) / 1.5 - s) < 1e-6 * abs(s) + 1e-14 * abs(c0[k])
        assert abs(s) > 0


def test_linear_hinge_channel_matches_eigenvalue_difference(wnf):
    # d lambda / d k_theta = (w^H b)(l v): perturb the hinge stiffness in L by -eps b l^T
    model = wnf.model
    E, L = model.E, model.L
    nq = model.n_q
    for (branch, label), pred in linear_channels(wnf).items():
        i = list(model.restoring.labels).index(label)
        lam = wnf.normal_form.eigenvalues[0 if branch == "L" else 1]
        eps = 1e-4 * abs(model.restoring.hinge_stiffness[list(model.restoring.hinge_index).index(i)])
        out = []
        for s in (eps, -eps):
            Lp = L.copy()
            Lp[nq + i, i] -= s
            ev = np.linalg.eigvals(np.linalg.solve(E, Lp))
            out.append(ev[np.argmin(np.abs(ev - lam))])
        fd = (out[0] - out[1]) / (2 * eps)
        # central difference: O(eps^2) truncation, eigenvalue rounding ~1e-13 / eps
        assert abs(fd - pred) < 1e-5 * abs(pred) + 1e-9


def test_hinge_sweep_rows_are_first_order_in_beta(wnf):
    from zfold_mbs.nonlinear.hinge_sweep import hinge_sweep

    sweep = hinge_sweep(wnf)
    rows = {r["beta"]: r for r in sweep.rows}
    assert sorted(rows) == [0.0, 0.25, 0.762, 1.5]
    for b in (0.25, 0.762, 1.5):
        for k, pred in rows[b]["eq53b_predicted_change"].items():
            got = complex(*rows[b]["coefficients"][k]) - complex(*rows[0.0]["coefficients"][k])
            assert abs(got - complex(*pred)) < 1e-6 * abs(complex(*pred)) + 1e-14 * abs(complex(*rows[0.0]["coefficients"][k]))
    # the changes are ~1e-9 relative: the trajectory responds linearly in beta, so the ratios of the
    # largest amplitude differences equal the ratios of beta. max_dr_H (~1e-14 on r_H ~ 0.05) is at
    # the floor of the integration (rtol 1e-13) and is not checked
    for key in ("max_dr_L", "max_coefficient_change_ppm"):
        ratio = rows[1.5][key] / rows[0.25][key]
        assert ratio == pytest.approx(6.0, rel=0.05)


def test_paper_table7_recomputed_from_its_table5():
    # the paper's Table 5 at the unfolding its Table 7 orbits imply (docs/orbits.md): the moduli are
    # predictions (6 published digits, +-5e-7, plus the inference's ~1e-6); the period ratio and the
    # delta consistency follow from the published periods and amplitudes (3-6 digits)
    from zfold_mbs.nonlinear.orbits import paper_table7_from_table5

    got = paper_table7_from_table5()
    assert got["largest_nontrivial_modulus"][0] == pytest.approx(0.999970, abs=2e-6)
    assert got["largest_nontrivial_modulus"][1] == pytest.approx(0.999852, abs=2e-6)
    assert got["period_ratio"] == pytest.approx(1.99627, abs=1e-5)
    assert got["delta_mismatch"] < 0.01


def test_hinge_energy_share_is_the_spring_energy_of_the_critical_modes(wnf):
    # Eq. (34) share of hinge h in v (q part) from the block stiffness, against the spring's own
    # energy k_h |theta_h|^2 / 2 (k_h of the restoring force, i.e. the card's hinge law) over the
    # modal strain energy Re(v^H K_s v) / 2. K_s is Exudyn's numerical tangent, whose hinge entry
    # differs from the spring constant by ~2e-8 relative (measured), hence 1e-6
    model = wnf.model
    man = wnf.normal_form.manifold
    K_s = model.coupled.structure.K_s
    shares = hinge_energy_shares(wnf)
    assert len(shares) == 2 * len(model.restoring.hinge_index)
    for (branch, label), share in shares.items():
        v = man.V[: model.n_q, 0 if branch == "L" else 2]
        i = list(model.restoring.labels).index(label)
        k_h = model.restoring.hinge_stiffness[list(model.restoring.hinge_index).index(i)]
        ref = 0.5 * k_h * abs(v[i]) ** 2 / (0.5 * np.real(np.vdot(v, K_s @ v)))
        assert abs(share - ref) <= 1e-6 * ref + 1e-15
        assert 0.0 <= share < 1.0
