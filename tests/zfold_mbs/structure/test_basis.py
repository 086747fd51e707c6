"""Reduced structural basis (Eq. 23, 26, 27) and the StructuralModel interface.

References: the Rayleigh-Ritz theorems (upper bound, nesting), the full-order Exudyn
model, exact kinematics of the hinge coordinates, the exact nonlinear pose map.
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from zfold_mbs.structure.basis import structural_model
from zfold_mbs.card import load_card
from zfold_mbs.structure.hinges import hinge_stiffnesses

MODELS = Path(__file__).resolve().parents[3] / "models"
FOLDS = (0.0, 30.0, 60.0)


@pytest.fixture(scope="module")
def baseline():
    # uniform test wing (identical components, cg on the axis): the analytic references hold
    # whatever the calibrated baseline card contains
    return load_card(Path(__file__).resolve().parents[2] / "data" / "zfold_uniform.toml")


@pytest.fixture(scope="module")
def models(baseline):
    return {fold: structural_model(baseline.with_configuration(fold_deg=fold)) for fold in FOLDS}


def test_labels_follow_eq23(models):
    sm = models[30.0]
    assert sm.labels == ("IP1", "B1", "T1", "IP2", "B2", "T2", "IP3", "B3", "T3", "theta12", "theta23")
    assert sm.Phi.shape == (sm.full.M.shape[0], 11)
    assert {k: list(v) for k, v in sm.block_indices.items()} == {
        "B1": [0, 1, 2], "B2": [3, 4, 5], "B3": [6, 7, 8], "J12": [9], "J23": [10]
    }


@pytest.mark.parametrize("fold", FOLDS)
def test_basis_satisfies_clamp_and_hinge_constraints(models, fold):
    sm = models[fold]
    # rigid transport and hinge rotations are exact to first order: C Phi = 0 to round-off
    assert np.abs(sm.full.C @ sm.Phi).max() < 1e-12


@pytest.mark.parametrize("fold", FOLDS)
def test_hinge_relative_rotation_equals_theta(models, fold):
    sm = models[fold]
    geo = sm.stations
    for h, label in enumerate(("theta12", "theta23")):
        a, b = geo.stations(h)[-1], geo.stations(h + 1)[0]
        rel = sm.dtheta_dq[b] - sm.dtheta_dq[a]  # (3, n_q) global
        expected = np.zeros_like(rel)
        expected[0, sm.index(label)] = 1.0  # unit rotation about the hinge axis e_x, nothing else
        np.testing.assert_allclose(rel, expected, atol=1e-12)
        np.testing.assert_allclose(sm.du_dq[b], sm.du_dq[a], atol=1e-12)  # the hinge point does not open


@pytest.mark.parametrize("fold", FOLDS)
def test_stiffness_is_block_diagonal_with_the_hinge_springs(models, fold):
    sm = models[fold]
    # each elastic vector strains only its own component and a hinge coordinate only its
    # spring: off-block entries are round-off of the axial stiffness (~1e10 x 1e-16 x size)
    assert sm.block_residual < 1e-7
    np.testing.assert_allclose(sum(sm.block_stiffness.values()), sm.K_s, atol=1e-7 * np.abs(sm.K_s).max())
    k = hinge_stiffnesses(sm.card)
    for h, label in enumerate(("theta12", "theta23")):
        i = sm.index(label)
        assert sm.K_s[i, i] == pytest.approx(k[h], rel=1e-8)


@pytest.mark.parametrize("fold", FOLDS)
def test_reduced_frequencies_bound_full_order_from_above(models, fold):
    sm = models[fold]
    n = sm.n_q
    # Rayleigh-Ritz: the reduced space lies in the constrained space, so each reduced
    # frequency is >= the full-order one of the same rank (round-off 1e-9)
    assert np.all(sm.frequencies_hz >= sm.full.frequencies_hz[:n] * (1 - 1e-9))
    assert np.all(np.linalg.eigvalsh(sm.M_s) > 0) and np.all(np.linalg.eigvalsh(sm.K_s) > 0)


# Measured (11 coordinates, baseline card, error of reduced vs full order, lowest five):
#   fold  0: 0.01 %, 14.7 %, 0.01 %, 0.07 %, 47 %   (B1, B2, IP1, T1, B3)
#   fold 30: 0.01 %, 0.26 %, 15 %,   0.34 %, 62 %   (B1, T1, B2, T2, B3)
#   fold 60: 0.01 %, 0.28 %, 0.50 %, 18 %,   71 %   (B1, T1, T2, B2, B3)
# One out-of-plane vector per component (3 B + 2 stiff hinges) cannot carry the 2nd and 3rd
# bending modes of the chain: the 11-coordinate basis is accurate for the first mode of each
# family only. Two vectors per family (20 coordinates) bring all five within 0.9 %.
FIRST_OF_FAMILY = {0.0: (0, 2, 3), 30.0: (0, 1, 3), 60.0: (0, 1, 2)}


@pytest.mark.parametrize("fold", FOLDS)
def test_eleven_coordinates_reproduce_the_first_mode_of_each_family(models, fold):
    sm = models[fold]
    for i in FIRST_OF_FAMILY[fold]:
        # tolerance 3 % (the paper's basis-quality level) (measured <= 0.5 %)
        assert sm.frequencies_hz[i] == pytest.approx(sm.full.frequencies_hz[i], rel=0.03), i


@pytest.mark.parametrize("fold", FOLDS)
def test_two_vectors_per_family_reproduce_the_lowest_five(baseline, fold):
    card = dataclasses.replace(
        baseline, reduction=dataclasses.replace(baseline.reduction, vectors_per_family=2, structural_order=None)
    ).with_configuration(fold_deg=fold)
    sm = structural_model(card)
    assert sm.n_q == 20
    # within 3 % for the lowest five (measured <= 0.83 %)
    np.testing.assert_allclose(sm.frequencies_hz[:5], sm.full.frequencies_hz[:5], rtol=0.03)


def test_clamped_free_vectors_miss_the_joint_curvature(baseline):
    # the tip loading of the component-local vectors matters: clamped-free vectors have zero
    # curvature at every joint and stiffen the first bending mode by ~12 % (measured 12.1 %)
    sm = structural_model(baseline, loaded=False)
    assert sm.frequencies_hz[0] / sm.full.frequencies_hz[0] - 1 > 0.05


def test_nested_orders(baseline, models):
    ref = models[0.0]
    previous = None
    for r_s in range(3, 10):
        card = dataclasses.replace(baseline, reduction=dataclasses.replace(baseline.reduction, structural_order=r_s))
        sm = structural_model(card)
        assert sm.labels == ref.labels[:r_s] + ("theta12", "theta23")
        np.testing.assert_array_equal(sm.Phi, ref.Phi[:, list(range(r_s)) + [9, 10]])
        if previous is not None:
            # nested Ritz spaces: every eigenvalue is non-increasing as the space grows
            # (Cauchy interlacing), to round-off
            n = previous.size
            assert np.all(sm.frequencies_hz[:n] <= previous * (1 + 1e-9))
        previous = sm.frequencies_hz


def test_modal_damping_gives_the_card_ratio(models):
    sm = models[30.0]
    zeta = sm.card.damping.modal_ratio
    n = sm.n_q
    # independent: eigenvalues of the first-order system, damping ratio -Re(lambda)/|lambda|
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(sm.M_s, sm.K_s), -np.linalg.solve(sm.M_s, sm.C_s)]])
    lam = np.linalg.eigvals(A)
    ratios = -lam.real / np.abs(lam)
    np.testing.assert_allclose(ratios, zeta, rtol=1e-6)
    np.testing.assert_allclose(np.sort(np.abs(lam.imag))[::2], 2 * np.pi * sm.frequencies_hz * math.sqrt(1 - zeta**2), rtol=1e-6)


@pytest.mark.parametrize("fold", (30.0,))
def test_station_jacobians_match_finite_differences_of_exact_poses(models, fold):
    sm = models[fold]
    rng = np.random.default_rng(2)
    q = rng.standard_normal(sm.n_q)
    eps = 1e-5
    p_plus, R_plus = sm.poses(eps * q)
    p_minus, R_minus = sm.poses(-eps * q)
    # central differences: truncation O(eps^2 |q|^2 / L) ~ 1e-9, round-off ~1e-16 / eps
    du = (p_plus - p_minus) / (2 * eps)
    np.testing.assert_allclose(du, sm.du_dq @ q, atol=1e-7)
    dth = (Rotation.from_matrix(R_plus @ np.transpose(R_minus, (0, 2, 1))).as_rotvec()) / (2 * eps)
    np.testing.assert_allclose(dth, sm.dtheta_dq @ q, atol=1e-7)
    # frames stay orthonormal, and the reference is recovered at q = 0
    p0, R0 = sm.poses(np.zeros(sm.n_q))
    np.testing.assert_allclose(p0, sm.stations.r0, atol=1e-14)
    np.testing.assert_allclose(R0, sm.stations.R0, atol=1e-14)


def test_fold_sweep_is_smooth_and_even(baseline):
    folds = np.arange(0.0, 60.1, 5.0)
    F = np.array([structural_model(baseline.with_configuration(fold_deg=f)).full.frequencies_hz[:5] for f in folds])
    step = np.abs(np.diff(F, axis=0)) / F[:-1]
    second = np.abs(F[2:] - 2 * F[1:-1] + F[:-2]) / F[1:-1]
    # continuity at the 5 deg resolution: no mode moves by more than 30 % per step (measured
    # max 23 %, where the torsion of component 1 couples to the lifted outboard mass and
    # drops from 3.0 to 0.46 Hz over 60 deg, with a veering against B2 near 10 deg)
    assert step.max() < 0.30
    # the isolated first bending branch is smooth: |second difference| < 0.5 % (measured 0.27 %)
    assert second[:, 0].max() < 5e-3
    # even in phi: the mirror image (phi -> -phi; the card keeps phi in [0, 90), so the mirror is
    # made by negating every fold_sign, the reference hinge rotation being fold_sign * phi) has the
    # same spectrum, to the precision of Exudyn's stiffness matrix (entries ~1e-10 max|K|, see
    # test_structure; the effectively rigid EA limits the soft modes to ~1e-6 relative)
    flipped = tuple(dataclasses.replace(h, fold_sign=-h.fold_sign) for h in baseline.hinges)
    mirror = dataclasses.replace(baseline, hinges=flipped).with_configuration(fold_deg=30.0)
    np.testing.assert_allclose(structural_model(mirror).full.frequencies_hz[:10], 
                               structural_model(baseline.with_configuration(fold_deg=30.0)).full.frequencies_hz[:10], rtol=1e-5)


def test_goland_basis_two_per_family():
    card = load_card(MODELS / "goland.toml")
    sm = structural_model(card)
    assert sm.labels == ("IP1.1", "IP1.2", "B1.1", "B1.2", "T1.1", "T1.2")
    # a single clamped component: its own eigenvectors, so its lowest four modes are exact
    # (bending-torsion coupled by the 10 % chord cg offset)
    # to the eigenvalue precision of the stiff full-order problem: absolute error ~ eps lambda_max
    # with lambda_max / lambda ~ 1e10 (effectively rigid EA, GA), i.e. ~1e-6 relative
    np.testing.assert_allclose(sm.frequencies_hz[:4], sm.full.frequencies_hz[:4], rtol=1e-5)
    assert sm.axis_chord_fraction == pytest.approx(0.33, abs=1e-12)
