"""Periodic orbits of the 1:2 normal form by shooting and Floquet (Eq. 44, 46, 50, 52).

References: the closed forms of the two relative-equilibrium families (module
docstring of ``analyses.normal_form.periodic``: the Hopf cycle in z_L = 0 with its
radial and transverse multipliers; the phase-locked fixed point of Eq. 46 with
multipliers exp(T eig J_q)), a central-difference check of the exact Jacobian, and
the paper's Table 7 (docs/references.md Sec. 6.2) reproduced from its Table 5
coefficients at the unfolding its orbits imply.
"""
import math

import numpy as np
import pytest

from analyses.continuation import fd_jacobian
from analyses.errors import AnalysisInputError
from analyses.normal_form.periodic import (DoubleHopfField, hopf_cycle, orbit_from_guess, phase_locked_states,
                                           unfolding_for_amplitudes)

# the paper's Table 5 and Table 7 (docs/references.md Sec. 6.1-6.2)
TABLE5 = {"c": -9.72256e-6 + 8.82713e-7j, "d": 6.56222e-5 + 7.00013e-5j, "a_LL": -1.07156e-4 + 2.58105e-4j,
          "a_LH": -5.73001e-5 + 2.26682e-5j, "a_HL": -5.63422e-4 + 1.54298e-3j, "a_HH": -6.60319e-5 + 1.28463e-4j}
OMEGA0 = 28.2743339
T_HIGH_S, T_MIXED_S = 0.758762601, 1.51469681
PEAK_HIGH, PEAK_MIXED = 0.233193, (0.126278, 0.002904)
LARGEST_HIGH, LARGEST_MIXED = 0.999970, 0.999852


def _field(beta_L, beta_H, omega_L, delta, coefficients=TABLE5):
    return DoubleHopfField(beta_L + 1j * omega_L, beta_H + 1j * (2 * omega_L + delta), coefficients)


def _match(a, b):
    """max |a_i - b_pi(i)| over the best pairing (multiplier sets)."""
    from scipy.optimize import linear_sum_assignment

    cost = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    r, c = linear_sum_assignment(cost)
    return float(cost[r, c].max())


def test_jacobian_matches_central_differences():
    f = _field(1e-6, 3e-6, 0.1465, -5e-4)
    rng = np.random.default_rng(1)
    for _ in range(3):
        x = rng.normal(scale=0.2, size=4)
        J = f.jacobian(x)
        # central differences at h ~ 1e-6: truncation ~h^2 |N'''| ~ 1e-15, rounding ~1e-16 / h
        assert np.max(np.abs(J - fd_jacobian(f.real, x))) < 1e-9 * max(1.0, np.abs(J).max())


@pytest.mark.parametrize("delta", [-5e-4, -4.5e-6], ids=["complex-L-exponents", "real-L-exponents"])
def test_high_frequency_cycle_matches_closed_form(delta):
    f = _field(1.7e-6, 3.6e-6, 0.1465, delta)
    hc = hopf_cycle(f)
    assert abs(hc.r_H**2 + f.lam_H.real / TABLE5["a_HH"].real) < 1e-15
    # guess: amplitude 3 % off, period 5e-4 off (a 2 % period error lets Newton trade the
    # weakly determined amplitude, multiplier 1 - 1.5e-4, for phase and find the origin)
    orb = orbit_from_guess(f, np.array([0.0, 1.03 * hc.r_H * np.exp(0.4j)]), 1.0005 * hc.period)
    # the flow error over one period (~1e-11, rtol 1e-12) divided by 1 - rho_radial (1.5e-4)
    # bounds the amplitude error, ~1e-7; the period moves by 2 Im(a_HH) r dr T / Omega ~ 1e-10 T
    assert abs(orb.period - hc.period) < 1e-9 * hc.period
    rL, rH = orb.peak_amplitudes
    assert rL == 0.0                                   # z_L = 0 is invariant
    assert abs(rH - hc.r_H) < 1e-6
    assert abs(np.abs(orb.z[:, 1]).min() - rH) < 1e-9   # a circle
    assert orb.residual < 1e-10 and orb.closure < 1e-10
    # multipliers from the variational equations (Eq. 52) vs the closed form: the monodromy
    # is accurate to the integration tolerance; eigenvalues of the near-double L pair
    # are sensitive as sqrt(error) when the L exponents nearly coincide
    assert _match(orb.multipliers, hc.multipliers) < 1e-7
    assert orb.trivial_distance < 1e-9
    assert abs(abs(orb.multipliers[np.argmin(np.abs(orb.multipliers - hc.multipliers[1]))])
               - math.exp(-2 * f.lam_H.real * hc.period)) < 1e-8
    if delta == -4.5e-6:   # Im mu ~ 0 < |kappa|: two real L exponents
        assert abs(hc.l_exponents[0].imag) == 0 and hc.l_exponents[0].real != hc.l_exponents[1].real


def test_mixed_orbit_matches_phase_locked_fixed_point():
    bL, bH, delta, _ = unfolding_for_amplitudes(TABLE5, PEAK_HIGH, *PEAK_MIXED)[1]
    f = _field(bL, bH, 0.1467, delta)
    states = phase_locked_states(f)
    state = min(states, key=lambda s: abs(s.r_L - PEAK_MIXED[0]) + abs(s.r_H - PEAK_MIXED[1]))
    # the constructed state is found (root-finder tolerance)
    assert abs(state.r_L - PEAK_MIXED[0]) < 1e-9 and abs(state.r_H - PEAK_MIXED[1]) < 1e-10
    orb = orbit_from_guess(f, state.z0 * (1 + 1e-3) * np.array([1, np.exp(0.01j)]), state.period * 1.001)
    assert abs(orb.period - state.period) < 1e-9 * state.period
    rL, rH = orb.peak_amplitudes
    assert abs(rL - state.r_L) < 1e-9 and abs(rH - state.r_H) < 1e-10
    assert orb.psi_interval < 1e-8                     # psi constant on a relative equilibrium
    # J_q by central differences (step 1e-6 relative): multipliers to ~1e-9
    assert _match(orb.multipliers, state.multipliers) < 1e-7


def test_paper_table7_from_table5():
    """The paper's Floquet moduli from its coefficients at the unfolding its orbits imply.

    Inputs: Table 5, the two periods and three peak amplitudes of Table 7 / Sec. VI B; they fix
    beta_H, omega_H (high orbit), beta_L, delta and omega_L (mixed orbit, Eq. 46 and theta_L').
    Predictions (not used above): the largest nontrivial multiplier moduli 0.999970, 0.999852.
    """
    rows = unfolding_for_amplitudes(TABLE5, PEAK_HIGH, *PEAK_MIXED)
    assert len(rows) == 2
    T_high, T_mixed = T_HIGH_S * OMEGA0, T_MIXED_S * OMEGA0
    omega_H = 2 * math.pi / T_high - TABLE5["a_HH"].imag * PEAK_HIGH**2
    best = []
    for bL, bH, delta, psi in rows:
        probe = _field(bL, bH, 0.0, delta)
        omega_L = 2 * math.pi / T_mixed - probe.theta_L_rate(*PEAK_MIXED, psi)
        # consistency of the paper's numbers: omega_H - 2 omega_L against the Eq. (46c) delta
        best.append((abs(omega_H - 2 * omega_L - delta), bL, bH, delta, omega_L))
    mismatch, bL, bH, delta, omega_L = min(best)
    # one branch agrees to 0.5 % of delta (the paper's amplitudes carry 3-6 digits)
    assert mismatch < 0.01 * abs(delta)
    f = DoubleHopfField(bL + 1j * omega_L, bH + 1j * omega_H, TABLE5)
    high = orbit_from_guess(f, hopf_cycle(f).z0, hopf_cycle(f).period)
    state = min(phase_locked_states(f), key=lambda s: abs(s.r_L - PEAK_MIXED[0]))
    mixed = orbit_from_guess(f, state.z0, state.period)
    assert abs(high.period / OMEGA0 - T_HIGH_S) < 1e-8
    assert abs(mixed.period / OMEGA0 - T_MIXED_S) < 2e-6 * T_MIXED_S     # omega_H - 2 omega_L != delta
    assert abs(mixed.period / high.period - 1.99627) < 1e-5
    # the published moduli carry 6 digits (+-5e-7); the inferred unfolding adds ~1e-6
    assert abs(high.largest_nontrivial_modulus - LARGEST_HIGH) < 2e-6
    assert abs(mixed.largest_nontrivial_modulus - LARGEST_MIXED) < 2e-6
    assert high.largest_nontrivial_modulus < 1 and mixed.largest_nontrivial_modulus < 1
    assert abs(mixed.peak_amplitudes[0] - PEAK_MIXED[0]) < 1e-4 * PEAK_MIXED[0]


def test_no_cycle_is_an_input_error():
    with pytest.raises(AnalysisInputError, match="no high-frequency cycle"):
        hopf_cycle(_field(1e-6, -3e-6, 0.1465, 1e-4))
    with pytest.raises(AnalysisInputError, match="lack"):
        DoubleHopfField(1j, 2j, {"c": 1.0})
