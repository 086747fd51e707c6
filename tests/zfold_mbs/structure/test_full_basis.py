"""Full structural basis (every structural degree of freedom; zfold_mbs.structure.basis, "Full basis").

References: the full-order Exudyn linearization (its own orthonormal constraint nullspace,
an independent basis of the same space), the Rayleigh-Ritz theorem, the exact nonlinear pose
map (finite differences), and the family basis on the Goland wing (docs/references.md Sec. 4).
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.spatial.transform import Rotation

from zfold_mbs.structure.basis import structural_model
from zfold_mbs.card import load_card, parse_card
from zfold_mbs.errors import InputError

MODELS = Path(__file__).resolve().parents[3] / "models"
EPS = np.finfo(float).eps


def _with_basis(card, basis, **reduction):
    red = dataclasses.replace(card.reduction, structural_basis=basis, **reduction)
    return dataclasses.replace(card, reduction=red)


@pytest.fixture(scope="module")
def baseline():
    card = load_card(MODELS / "zfold_baseline.toml").with_configuration(fold_deg=30.0)
    return card


@pytest.fixture(scope="module")
def full(baseline):
    return structural_model(baseline, basis="full")


def _reference_frequencies(fo, n):
    """Lowest n frequencies [Hz] of the full-order system on Exudyn's orthonormal nullspace N,
    from the flexibility form (mu = 1/lam is accurate for the low modes; independent of Phi)."""
    Kn, Mn = fo.N.T @ fo.K @ fo.N, fo.N.T @ fo.M @ fo.N
    d = 1.0 / np.sqrt(np.diag(Kn))
    mu = sla.eigh(d[:, None] * Mn * d, d[:, None] * Kn * d, eigvals_only=True)[::-1]
    return np.sqrt(1.0 / mu[:n]) / (2 * np.pi)


def test_full_basis_spans_the_constraint_nullspace(full):
    fo = full.full
    # 3 components x 8 elements x 6 node coordinates + 2 hinges = 146 = dim null(C)
    assert full.n_q == fo.N.shape[1] == 146
    assert np.abs(fo.C @ full.Phi).max() < 1e-12
    # full column rank inside null(C): the projection onto N loses nothing (relative round-off)
    s = np.linalg.svd(fo.N.T @ full.Phi / np.linalg.norm(full.Phi, axis=0), compute_uv=False)
    assert s.min() > 1e-6


def test_full_basis_reproduces_the_full_order_frequencies(full):
    ref = _reference_frequencies(full.full, 10)
    # The frequencies of the double-precision K are defined only to the round-off of the strain
    # energy x^T K x with effectively rigid EA, GA: eps x^T |K| x / x^T K x (= 2e-6 on the first
    # mode; re-rotating N randomly moves it by 5e-7). Tolerance: 1e-8 or that floor.
    x = full.Phi @ full.modes[:, :10]
    floor = EPS * np.einsum("ij,ik,kj->j", np.abs(x), np.abs(full.full.K), np.abs(x)) / np.einsum(
        "ij,ik,kj->j", x, full.full.K, x)
    err = np.abs(full.frequencies_hz[:10] / ref - 1)
    assert np.all(err <= np.maximum(1e-8, floor)), (err, floor)  # measured <= 7e-8 on mode 1, <= 2e-9 above


def test_reduced_matrices_are_symmetric_positive_definite(full):
    for A in (full.M_s, full.K_s):
        assert np.array_equal(A, A.T)
        assert np.linalg.eigvalsh(A).min() > 0
    # the modes are mass-orthonormal (Gram-Schmidt of the stiff ones, module docstring)
    X = full.modes
    np.testing.assert_allclose(X.T @ full.M_s @ X, np.eye(full.n_q), atol=1e-7)


def test_block_structure_and_equal_strain_energy(full):
    # every component vector strains only its component and a hinge coordinate only its spring
    assert full.block_residual < 1e-8
    assert sorted(full.block_indices) == ["B1", "B2", "B3", "J12", "J23"]
    assert [len(full.block_indices[b]) for b in ("B1", "B2", "B3")] == [48, 48, 48]
    # the component vectors are K-orthogonal and scaled to one strain energy per component
    for b in ("B1", "B2", "B3"):
        ix = full.block_indices[b]
        Kb = full.K_s[np.ix_(ix, ix)]
        np.testing.assert_allclose(Kb, Kb[0, 0] * np.eye(len(ix)), atol=1e-6 * Kb[0, 0])


def test_family_basis_is_a_subspace_of_the_full_basis(baseline, full):
    family = structural_model(_with_basis(baseline, "family", vectors_per_family=2, structural_order=None))
    for j, label in enumerate(family.labels):
        col = full.Phi[:, full.index(label)]
        a = family.Phi[:, j] @ col / (col @ col)
        # the same clamped-component eigenvector, scaled (hinge coordinates: identical)
        np.testing.assert_allclose(family.Phi[:, j], a * col, atol=1e-12 * np.abs(col).max() * abs(a))
        assert a >= 1.0 - 1e-12  # the full basis only scales the stiffer vectors down
    # Rayleigh-Ritz: the family frequencies bound the full ones of the same rank from above
    n = family.n_q
    assert np.all(family.frequencies_hz >= full.frequencies_hz[:n] * (1 - 1e-7))
    # on this card the paper's 11 coordinates are far off above the first mode (measured at
    # 30 deg: +0.4, +16, +27, +32 % on modes 2-5): the reason for the full basis
    paper = structural_model(baseline)
    assert np.max(paper.frequencies_hz[:5] / full.frequencies_hz[:5] - 1) > 0.1


def test_station_jacobians_match_finite_differences_of_exact_poses(full):
    rng = np.random.default_rng(3)
    q = rng.standard_normal(full.n_q)
    du, dth = full.station_motion(q)
    q /= max(np.abs(du).max(), np.abs(dth).max())  # station motion of order 1 m, 1 rad
    eps = 1e-5
    p_plus, R_plus = full.poses(eps * q)
    p_minus, R_minus = full.poses(-eps * q)
    # central differences: truncation O(eps^2) ~ 1e-10, round-off ~1e-16 / eps ~ 1e-11
    np.testing.assert_allclose((p_plus - p_minus) / (2 * eps), full.du_dq @ q, atol=1e-6)
    dth_fd = Rotation.from_matrix(R_plus @ np.transpose(R_minus, (0, 2, 1))).as_rotvec() / (2 * eps)
    np.testing.assert_allclose(dth_fd, full.dtheta_dq @ q, atol=1e-6)


def test_card_key_selects_the_basis_and_is_validated(baseline):
    data = {
        "model": {"name": "t", "reference_frequency_hz": 4.5},
        "air": {"density": 1.2},
        "configuration": {"offset": -0.2, "fold_deg": 0.0},
        "component": [{"length": 1.0, "chord": 0.2, "mass_per_length": 1.0, "polar_inertia": 0.01,
                       "ei_out": 1.0, "ei_in": 10.0, "gj": 1.0}],
        "grid": {"beam_elements": 4, "chord_panels": 2, "wake_rows": 4, "wake_spacing": 0.5},
        "flutter": {"speed_min": 1.0, "speed_max": 2.0},
    }
    # a card that names no structural order gets the accurate default; naming one picks the family basis
    # (this assertion was "family" before the auto basis existed)
    assert parse_card(data).reduction.structural_basis == "auto"
    assert parse_card({**data, "reduction": {"vectors_per_family": 1}}).reduction.structural_basis == "family"
    with pytest.raises(InputError, match=r"^reduction\.vectors_per_family: not used with structural_basis = 'auto'"):
        parse_card({**data, "reduction": {"structural_basis": "auto", "vectors_per_family": 2}})
    card = parse_card({**data, "reduction": {"structural_basis": "full"}})
    sm = structural_model(card)
    assert sm.n_q == 6 * 4 == card.n_elastic  # one clamped component: every node coordinate
    with pytest.raises(InputError, match=r"^reduction\.structural_basis: .*'modal'"):
        parse_card({**data, "reduction": {"structural_basis": "modal"}})
    with pytest.raises(InputError, match=r"^reduction\.structural_order: not used"):
        parse_card({**data, "reduction": {"structural_basis": "full", "structural_order": 2}})
    with pytest.raises(InputError, match=r"^basis: "):
        structural_model(card, basis="modal")


def test_goland_flutter_speed_full_vs_family_basis():
    from zfold_mbs.flutter.study import flutter_study

    card = load_card(MODELS / "goland.toml")
    # zeta_s = 1e-3 on both: at zeta_s = 0 (the card) the full basis has ~15 branches above
    # 1000 rad/s whose Re lam changes sign outside the wake resolution ('unresolved', excluded
    # from the envelope; test_goland_full_basis_at_zero_damping). This damping removes them and
    # moves U_f by +0.2 % for both bases (measured at zeta_s = 0: 167.152 vs 167.171 m/s).
    card = dataclasses.replace(card, damping=dataclasses.replace(card.damping, modal_ratio=1e-3))
    family = flutter_study(card)
    full = flutter_study(_with_basis(card, "full"))
    assert full.primitives.n_q == 96
    # bending-torsion flutter is carried by B1.1, T1.1 in both bases: within 1 % (brief);
    # measured -0.011 % (full-order wake: -0.012 %)
    assert full.flutter_speed == pytest.approx(family.flutter_speed, rel=0.01)
    assert full.flutter_frequency == pytest.approx(family.flutter_frequency, rel=0.01)
    # and both within 1 % of SHARPy's 166 m/s... plus the 1 % of our wake (docs/references.md Sec. 4)
    assert full.flutter_speed == pytest.approx(166.0, rel=0.02)


@pytest.mark.slow
def test_goland_full_basis_at_zero_damping():
    # the card's zeta_s = 0: the full basis has ~15 branches whose Re lam changes sign outside the
    # wake resolution; the crossing rule discards them from the bracket ends, before any Newton
    # refinement (docs/flutter.md, "Branch rules"), so this runs in seconds instead of minutes
    from zfold_mbs.flutter.study import flutter_study

    card = load_card(MODELS / "goland.toml")
    family, full = flutter_study(card), flutter_study(_with_basis(card, "full"))
    assert full.primitives.n_q == 96
    assert sum(b.status == "unresolved" for b in full.branches) >= 1
    # same bending-torsion flutter in both bases within 1 % (measured 167.1519 vs 167.1707 m/s, -0.011 %)
    assert full.flutter_speed == pytest.approx(family.flutter_speed, rel=0.01)
    assert full.flutter_frequency == pytest.approx(family.flutter_frequency, rel=0.01)
    f_hz = full.coupled.structure.frequencies_hz
    assert 2 * np.pi * f_hz[0] < full.flutter_frequency < 2 * np.pi * f_hz[1]  # between B1 and T1


def test_cli_structure_flag_reaches_the_study(monkeypatch):
    import argparse

    import zfold_mbs.flutter.study as fs
    from zfold_mbs.app.commands import flutter as cmd

    seen = {}

    class Stop(Exception):
        pass

    def fake_study(card, **kw):
        seen["card"] = card
        raise Stop

    monkeypatch.setattr(fs, "flutter_study", fake_study)
    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    for flag, basis, n_elastic, r_s in (("full", "full", 144, 144), ("family", "family", 9, 9)):
        with pytest.raises(Stop):
            cmd.run(parser.parse_args([str(MODELS / "zfold_baseline.toml"), "--structure", flag]))
        red = seen["card"].reduction
        assert red.structural_basis == basis
        # full: 6 x 8 node coordinates x 3 components, no r_s (the card's r_s = 9 is dropped)
        assert (seen["card"].n_elastic, seen["card"].structural_order) == (n_elastic, r_s)
