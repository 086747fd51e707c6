"""Eigenvalue derivatives (Eq. 37) and branch tangents (after Eq. 31) against central differences."""
import dataclasses

import numpy as np
import pytest

from _descriptor_models import random_primitives
from analyses.descriptor import assemble
from analyses.eigen import eig_dense
from analyses.errors import AnalysisInputError
from analyses.flutter import flutter_analysis
from analyses.sensitivity import (branch_tangent, dlambda_dprimitive, dlambda_dspeed,
                                  neutral_tangent)
from analyses.tracking import overlap_matrix


def _matched(p, U, ref):
    """Eigenpair of the pencil at U best matching ref = (v, w) by overlap (no frequency order)."""
    pen = assemble(p, U)
    r = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.3)
    k = int(np.argmax(overlap_matrix(pen.E, ref[0][:, None], ref[1][:, None], r.right, r.left)[0]))
    return r.eigenvalues[k]


def _perturbation(p, seed=5, scale=0.1):
    # a configuration-like action on aero, structure and wake blocks together
    rng = np.random.default_rng(seed)
    names = ("A1", "B1", "C1", "D1", "Ddot1", "Nq1", "Nv", "Ms", "Ks")
    dP = {n: scale * rng.standard_normal(getattr(p, n).shape) * np.abs(getattr(p, n)).max() for n in names}
    dP["Ms"] = dP["Ms"] + dP["Ms"].T   # keep the mass matrix symmetric
    return dP


def _shift(p, dP, mu):
    return dataclasses.replace(p, **{n: getattr(p, n) + mu * d for n, d in dP.items()})


@pytest.mark.parametrize("U", [0.6, 1.9, 3.2])
def test_speed_derivative_matches_central_difference(U):
    p = random_primitives(1)
    pen = assemble(p, U)
    r = eig_dense(pen.E, pen.L, select=lambda lam: (lam.imag > 0.5) & (lam.real > -0.6))
    dl = dlambda_dspeed(p, U, r.eigenvalues, r.right, r.left)
    h = 1e-4 * U
    for j in range(len(r)):
        ref = (r.right[:, j], r.left[:, j])
        fd = (_matched(p, U + h, ref) - _matched(p, U - h, ref)) / (2 * h)
        # truncation O(h^2 lam''') ~ 1e-8 U^2 and rounding eps/h ~ 1e-12: 1e-5 is the acceptance figure
        assert abs(dl[j] - fd) <= 1e-5 * abs(fd)


def test_primitive_derivative_matches_central_difference():
    p = random_primitives(1)
    dP = _perturbation(p)
    U = 1.4
    pen = assemble(p, U)
    r = eig_dense(pen.E, pen.L, select=lambda lam: (lam.imag > 0.5) & (lam.real > -0.6))
    dl = dlambda_dprimitive(p, U, r.eigenvalues, r.right, r.left, dP)
    h = 1e-5
    for j in range(len(r)):
        ref = (r.right[:, j], r.left[:, j])
        fd = (_matched(_shift(p, dP, h), U, ref) - _matched(_shift(p, dP, -h), U, ref)) / (2 * h)
        assert abs(dl[j] - fd) <= 1e-5 * abs(fd)


def test_branch_tangents_match_central_difference_of_neutral_points():
    p = random_primitives(1)
    dP = _perturbation(p, seed=11, scale=0.05)
    grid = np.linspace(0.05, 4.0, 14)
    base = flutter_analysis(p, grid)
    h = 1e-4
    plus, minus = flutter_analysis(_shift(p, dP, h), grid), flutter_analysis(_shift(p, dP, -h), grid)
    assert len(base.neutral) >= 2
    for j, n in base.neutral.items():
        dV, dw = neutral_tangent(p, n.speed, n.eigenvalue, n.right, n.left, dP)
        fdV = (plus.neutral[j].speed - minus.neutral[j].speed) / (2 * h)
        fdw = (plus.neutral[j].frequency - minus.neutral[j].frequency) / (2 * h)
        # neutral points are converged to ~1e-13, so the FD error is O(h^2) ~ 1e-8 relative
        assert abs(dV - fdV) <= 1e-5 * abs(fdV)
        assert abs(dw - fdw) <= 1e-5 * abs(fdw)


def test_branch_tangent_formula_and_transversality():
    # lam(V, mu) = (V - 1 - 2 mu) + i (3 + V + 5 mu): neutral at V0 = 1 + 2 mu, omega0 = 4 + 7 mu
    dV, dw = branch_tangent(-2.0 + 5.0j, 1.0 + 1.0j)
    assert dV == pytest.approx(2.0, abs=1e-15) and dw == pytest.approx(7.0, abs=1e-15)
    with pytest.raises(AnalysisInputError, match="transversal"):
        branch_tangent(1.0 + 0j, 1j)
