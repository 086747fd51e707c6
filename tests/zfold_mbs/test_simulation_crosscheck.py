"""Exudyn + UVLM free response against the descriptor eigenvalue (issue 7 "Must show").

Reference: the eigenvalue of the linear descriptor pencil (Eq. 21) of the same
card and grid (full-order wake, two structural vectors per family so that the
basis represents the full-order structure; structural damping removed because
the Exudyn model has none; zfold_mbs.crosscheck). The simulated response is
fitted by the matrix pencil (zfold_mbs.response_fit).

Tolerances (issue 7): frequency within 5 %, growth rate of the right sign and
within 20 %. They cover what separates the two models by construction: the
time-marching UVLM's discrete wake transport (rows shifted exactly per step,
O((omega dt)^2) per row against the first-order Eq. 73) and the staggered
coupling with its second-order predictor (O(dt^2) lag error), at omega dt ~ 0.1.
"""
import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.coupled import coupled_model
from zfold_mbs.crosscheck import crosscheck_card, free_response, pencil_eigenvalues, run_crosscheck

CARD = "models/zfold_baseline.toml"


def test_free_response_matches_least_damped_aeroelastic_eigenvalue_short():
    # short default-run variant: one speed (5 m/s), no flutter sweep; the reference is the
    # least-damped eigenvalue among the aerodynamically damped oscillatory roots (modes that
    # the air does not touch, e.g. in-plane bending, have Re = 0 without structural damping)
    # below 15 rad/s, where the two-vector basis is within 1 % of the full-order structure
    # (the lowest five modes; the sixth is 7 % high)
    card = crosscheck_card(load_card(CARD), fold_deg=0.0)
    model = coupled_model(card, reduce=False)
    U = 5.0
    lam, V = pencil_eigenvalues(model.full, U, damped=False)
    osc = (lam.imag > 1.0) & (lam.real < -1e-3) & (lam.imag < 15.0)
    j = np.flatnonzero(osc)[np.argmax(lam[osc].real)]
    ref = complex(lam[j])
    res, fit, _ = free_response(card, model, U, ref, V[:, j], duration=4.0, skip=0.5)
    got = fit.nearest(ref.imag)
    assert abs(got.imag / ref.imag - 1.0) < 0.05
    assert np.sign(got.real) == np.sign(ref.real)
    assert abs(got.real / ref.real - 1.0) < 0.2


@pytest.mark.slow
def test_free_response_matches_descriptor_eigenvalue_at_08_and_11_vf():
    card = crosscheck_card(load_card(CARD), fold_deg=0.0)
    flutter, checks = run_crosscheck(card)
    for c in checks:
        assert abs(c.frequency_error) < 0.05, (c.ratio, c.reference, c.fitted)
        assert np.sign(c.fitted.real) == np.sign(c.reference.real), (c.ratio, c.reference, c.fitted)
        assert abs(c.growth_error) < 0.2, (c.ratio, c.reference, c.fitted)
    assert checks[0].reference.real < 0 < checks[1].reference.real  # below / above the flutter speed
