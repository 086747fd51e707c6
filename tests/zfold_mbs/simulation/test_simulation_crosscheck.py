"""Exudyn + UVLM free response against the descriptor eigenvalue (docs/simulation.md).

Reference: the eigenvalue of the linear descriptor pencil (Eq. 21) of the same
card and grid (full-order wake, three structural vectors per family so that the
basis represents the full-order structure; structural damping removed because
the simulation runs with its modal damping off; zfold_mbs.simulation.crosscheck). The simulated response is
fitted by the matrix pencil (zfold_mbs.simulation.response_fit).

Tolerances: frequency within 5 %, growth rate of the right sign and
within 20 %. They cover what separates the two models by construction: the
time-marching UVLM's discrete wake transport (rows shifted exactly per step,
O((omega dt)^2) per row against the first-order Eq. 73) and the staggered
coupling with its second-order predictor (O(dt^2) lag error), at omega dt ~ 0.1.
"""
import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.coupling.primitives import coupled_model
from zfold_mbs.simulation.crosscheck import crosscheck_card, free_response, pencil_eigenvalues, run_crosscheck, separable_root

CARD = "models/zfold_baseline.toml"


def test_free_response_matches_least_damped_aeroelastic_eigenvalue_short():
    # short default-run variant: one speed (5 m/s), no flutter sweep. The reference is the
    # least-damped aerodynamically damped root (modes the air does not touch, e.g. in-plane
    # bending, have Re = 0 without structural damping) below 15 rad/s, where the basis is
    # within 0.1 % of the full-order structure, among the roots that a 4.5 s record can
    # separate from their neighbours (nearest other structural root >= 25 % away in frequency;
    # wake roots, damping ratio > 0.3, are not structural branches)
    card = crosscheck_card(load_card(CARD), fold_deg=0.0)
    model = coupled_model(card, reduce=False)
    U = 5.0
    lam, V = pencil_eigenvalues(model.full, U, damped=False)
    j = separable_root(lam)
    ref = complex(lam[j])
    res, fit, _ = free_response(card, model, U, ref, V[:, j], duration=4.5, skip=0.5)
    got = fit.nearest(ref)
    assert abs(got.imag / ref.imag - 1.0) < 0.05
    assert np.sign(got.real) == np.sign(ref.real)
    assert abs(got.real / ref.real - 1.0) < 0.2


@pytest.mark.slow
def test_free_response_matches_descriptor_eigenvalue_at_08_and_11_vf():
    # wake rows halved in length (48 rows of 0.15 c, same wake length) for both models: the
    # time-marching UVLM is first-order accurate in dt (aero.unsteady: the shed vorticity
    # sits half a row off), and near V_f the growth rate is a small difference of large
    # terms. Refining both wakes must keep the agreement (same tolerances).
    card = crosscheck_card(load_card(CARD), fold_deg=0.0, wake_refinement=2)
    flutter, checks = run_crosscheck(card)
    for c in checks:
        assert abs(c.frequency_error) < 0.05, (c.ratio, c.reference, c.fitted)
        assert np.sign(c.fitted.real) == np.sign(c.reference.real), (c.ratio, c.reference, c.fitted)
        assert abs(c.growth_error) < 0.2, (c.ratio, c.reference, c.fitted)
    assert checks[0].reference.real < 0 < checks[1].reference.real  # below / above the flutter speed


@pytest.mark.slow
def test_free_response_matches_descriptor_eigenvalue_on_card_grid():
    # The card's own wake grid (24 rows of 0.3 c, 6 chordwise panels: rows 1.8 panels long).
    # The force element marches aero.unsteady's discrete counterpart of aero.linear: lagged
    # Kutta with the quarter-row wake and the "lumped" rate weighting, so the two aerodynamic
    # models differ only by Eq. (73)'s first-order transport against the exact one-step shift
    # and BDF2 (O((omega dt)^2), omega dt ~ 0.1), plus the coupling's O(dt^2) lag.
    # Measured: growth -0.1 % / +0.3 %, frequency -0.07 % / -0.31 % at 0.8 / 1.1 V_f (the
    # earlier implicit scheme over N_w + 1 rows: +3.5 % / +24.2 %, -0.78 % / +1.85 %).
    # Asserted: the 20 % / 5 % and, tighter, 3 % / 1 % (ten times the measured gap
    # in growth, a margin for the fit of the record; the frequency is better determined).
    card = crosscheck_card(load_card(CARD), fold_deg=0.0)
    flutter, checks = run_crosscheck(card)
    assert checks[0].reference.real < 0 < checks[1].reference.real  # below / above the flutter speed
    for c in checks:
        assert np.sign(c.fitted.real) == np.sign(c.reference.real), (c.ratio, c.reference, c.fitted)
        assert abs(c.frequency_error) < 0.05 and abs(c.growth_error) < 0.2, (c.ratio, c.reference, c.fitted)
        assert abs(c.frequency_error) < 0.01, (c.ratio, c.reference, c.fitted)
        assert abs(c.growth_error) < 0.03, (c.ratio, c.reference, c.fitted)
