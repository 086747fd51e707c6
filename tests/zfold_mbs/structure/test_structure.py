"""Exudyn structure builder and full-order linearization.

References: docs/references.md Sec. 1 (Euler-Bernoulli / St-Venant cantilever),
exact rigid-body inertia integrals, the frequency_ratio rule, finite differences
of Exudyn's own residual.
"""
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from zfold_mbs.structure.beams import ROTARY_FLOOR
from zfold_mbs.card import Component, load_card
from zfold_mbs.structure.hinges import hinge_inertia, hinge_stiffnesses
from zfold_mbs.structure.linearize import linearize, set_tangent_state, tangent_residual
from zfold_mbs.rotations import rotation_x
from zfold_mbs.structure.builder import build_structure

MODELS = Path(__file__).resolve().parents[3] / "models"
BETA_N_L = (1.8751, 4.6941, 7.8548)  # docs/references.md Sec. 1


def _bending_hz(n, ei, m, L):
    return BETA_N_L[n - 1] ** 2 / (2 * math.pi) * math.sqrt(ei / (m * L**4))


def _torsion_hz(n, gj, ip, L):
    return (2 * n - 1) / (4 * L) * math.sqrt(gj / ip)


def _modes_by_family(structure, fo):
    """Constrained modes with their family from strain-energy shares (straight wing along +y)."""
    Mn, Kn = fo.N.T @ fo.M @ fo.N, fo.N.T @ fo.K @ fo.N
    lam, Y = sla.eigh(Kn, Mn)
    X = fo.N @ Y
    idx = structure.ode2_index[:, None] + np.arange(6)[None, :]
    out = {"IP": [], "B": [], "T": [], "axial": []}
    for j in range(X.shape[1]):
        x = X[:, j]
        e = (x * (fo.K @ x))[idx].sum(axis=0)  # ux uy uz | rot beam, fwd, normal (node frame)
        fam = {"IP": e[0] + e[5], "B": e[2] + e[4], "T": e[3], "axial": e[1]}
        out[max(fam, key=fam.get)].append(math.sqrt(lam[j]) / (2 * math.pi))
    return out


# a slender straight cantilever: EA, GA default to 1e4 max(EI)/h^2 (shear/axial effects < 1e-4);
# in-plane rotary inertia I_p / (m L^2) = 2e-4 changes the first in-plane frequency by < 0.05 %
CANTILEVER = Component(length=2.25, chord=0.18, mass_per_length=1.0, polar_inertia=1e-3, ei_out=2.0, ei_in=50.0, gj=1.0)


@pytest.fixture(scope="module")
def cantilever_modes():
    card = load_card(MODELS / "goland.toml")
    card = dataclasses.replace(card, components=(CANTILEVER,)).with_configuration(offset=0.0)
    out = {}
    for ne in (8, 16):
        st = build_structure(card, n_elements=ne)
        out[ne] = _modes_by_family(st, linearize(st))
    return out


def test_cantilever_matches_euler_bernoulli_and_st_venant(cantilever_modes):
    c = CANTILEVER
    ref = {
        ("B", 0): _bending_hz(1, c.ei_out, c.mass_per_length, c.length),
        ("B", 1): _bending_hz(2, c.ei_out, c.mass_per_length, c.length),
        ("IP", 0): _bending_hz(1, c.ei_in, c.mass_per_length, c.length),
        ("T", 0): _torsion_hz(1, c.gj, c.polar_inertia, c.length),
    }
    for (fam, n), f_ref in ref.items():
        err16 = abs(cantilever_modes[16][fam][n] / f_ref - 1)
        err8 = abs(cantilever_modes[8][fam][n] / f_ref - 1)
        # within 0.5 % at 16 elements (linear elements, O(h^2): measured <= 0.15 %)
        assert err16 < 5e-3, (fam, n, err16)
        # and converging: the error falls from 8 to 16 elements (O(h^2): by about 4x)
        assert err16 < 0.5 * err8, (fam, n, err8, err16)


@pytest.fixture(scope="module")
def baseline():
    # uniform test wing (identical components, cg on the axis): the analytic references hold
    # whatever the calibrated baseline card contains
    return load_card(Path(__file__).resolve().parents[2] / "data" / "zfold_uniform.toml")


def test_zfold_at_fold0_with_stiff_hinges_is_the_straight_cantilever(baseline):
    card = baseline.with_hinge_stiffness(1e6)  # EI/L = 3.5 N m: hinge compliance effect ~ 1e-6
    st = build_structure(card)
    modes = _modes_by_family(st, linearize(st))
    c = card.components[0]
    L = card.total_length
    ref = {
        ("B", 0): _bending_hz(1, c.ei_out, c.mass_per_length, L),
        ("B", 1): _bending_hz(2, c.ei_out, c.mass_per_length, L),
        ("IP", 0): _bending_hz(1, c.ei_in, c.mass_per_length, L),
        ("T", 0): _torsion_hz(1, c.gj, c.polar_inertia, L),
    }
    for (fam, n), f_ref in ref.items():
        # 0.5 %; 24 elements in total, linear-element error ~0.1 %, in-plane rotary
        # inertia I_p/(m L^2) = 8.5e-4 lowers the in-plane frequency by ~0.1 %
        assert modes[fam][n] == pytest.approx(f_ref, rel=5e-3), (fam, n)


@pytest.fixture(scope="module")
def zfold30(baseline):
    st = build_structure(baseline.with_configuration(fold_deg=30.0))
    return st, linearize(st)


def test_mass_and_stiffness_symmetric_and_definite(zfold30):
    st, fo = zfold30
    # Exudyn assembles both from symmetric element matrices: symmetric to round-off
    assert np.abs(fo.M - fo.M.T).max() <= 1e-12 * np.abs(fo.M).max()
    assert np.abs(fo.K - fo.K.T).max() <= 1e-12 * np.abs(fo.K).max()
    # M: every node carries a lumped mass and distributed rotary inertia -> positive definite
    assert np.linalg.eigvalsh(fo.M).min() > 0
    # K on the constraint nullspace (clamped, hinge-consistent) about the unloaded reference
    Kn = fo.N.T @ fo.K @ fo.N
    lam = np.linalg.eigvalsh(0.5 * (Kn + Kn.T))
    # (round-off of the axial stiffness ~1e10 is ~1e-6; the softest mode is ~0.05)
    assert lam.min() > 1e3 * np.finfo(float).eps * lam.max()
    # the nullspace is exact: C N = 0
    assert np.abs(fo.C @ fo.N).max() < 1e-12


def test_stiffness_equals_finite_differences_of_exudyn_residual(baseline):
    # K of the Lie-group tangent coordinates vs central differences of Exudyn's residual
    # under the exact map of set_tangent_state: truncation O(h^2) ~ 1e-12, round-off ~1e-10 / h
    card = baseline.with_configuration(fold_deg=40.0)
    st = build_structure(card, n_elements=2)
    fo = linearize(st)
    h = 1e-6
    K_fd = np.zeros_like(fo.K)
    for j in range(st.n_ode2):
        e = np.zeros(st.n_ode2)
        e[j] = h
        K_fd[:, j] = -(tangent_residual(st, e) - tangent_residual(st, -e)) / (2 * h)
    assert np.abs(K_fd - fo.K).max() < 1e-7 * np.abs(fo.K).max()


def test_cg_offset_rigid_body_inertia_of_goland():
    # Exact integrals over the span for the rigid motions heave w (+z) and pitch a about the
    # structural axis (+y): T = 1/2 [m L w'^2 + 2 S w' a' + I_p L a'^2] with S = -m d L
    # (a +y rotation moves the cg, d aft of the axis, by a e_y x d e_x = -a d e_z).
    # Trapezoid lumping and consistent rotary inertia integrate constants exactly.
    card = load_card(MODELS / "goland.toml")
    st = build_structure(card)
    fo = linearize(st)
    c = card.components[0]
    d = c.cg_offset * c.chord
    heave = np.zeros(st.n_ode2)
    pitch = np.zeros(st.n_ode2)
    for i in range(st.n_stations):
        j = st.ode2_index[i]
        heave[j + 2] = 1.0
        pitch[j + 3 : j + 6] = st.node_frames[i].T @ np.array([0.0, 1.0, 0.0])
    m_hh = heave @ fo.M @ heave
    m_hp = heave @ fo.M @ pitch
    m_pp = pitch @ fo.M @ pitch
    assert m_hh == pytest.approx(c.mass_per_length * c.length, rel=1e-12)
    assert m_hp == pytest.approx(-c.mass_per_length * d * c.length, rel=1e-12)
    # chordwise rotary floor does not enter a rotation about the beam axis
    assert m_pp == pytest.approx(c.polar_inertia * c.length, rel=1e-12)


def test_frequency_ratio_rule_gives_the_promised_stiffness(baseline):
    card = dataclasses.replace(
        baseline,
        components=tuple(dataclasses.replace(c, cg_offset=0.1, polar_inertia=2e-3) for c in baseline.components),
    )
    st = build_structure(card)
    fo = linearize(st)
    k = hinge_stiffnesses(card)
    omega0 = 2 * math.pi * 4.5
    for h, ratio in enumerate((1.05, 1.15)):
        # independent J: rigid rotation about the hinge axis e_x of all outboard stations,
        # J = e^T M e of the discrete model (lumped masses at the cg + section rotary inertia).
        # For the quadratic integrand m y^2 the trapezoid lumping errs by exactly
        # (Euler-Maclaurin) m h^2/12 [2y] over each component = m h^2 L / 6; the cg offset is
        # parallel to the axis and the rotary inertia is consistent, so both are exact.
        e = np.zeros(st.n_ode2)
        hinge_point = st.geometry.tips[h]
        for i in np.flatnonzero(st.geometry.component > h):
            j = st.ode2_index[i]
            e[j : j + 3] = np.cross([1.0, 0.0, 0.0], st.geometry.r0[i] - hinge_point)
            e[j + 3 : j + 6] = st.node_frames[i].T @ np.array([1.0, 0.0, 0.0])
        J_discrete = e @ fo.M @ e
        n_out = 2 - h
        J_card = J_discrete - n_out * 0.35 * (0.75 / 8) ** 2 * 0.75 / 6
        assert k[h] == pytest.approx((ratio * omega0) ** 2 * J_card, rel=1e-10)
        # the analytic J by hand for the 0.75 m components
        m, L, ip = 0.35, 0.75, 2e-3
        J_hand = sum(m * ((a + L) ** 3 - a**3) / 3 + ROTARY_FLOOR * ip * L for a in np.arange(2 - h) * L)
        assert hinge_inertia(card, h) == pytest.approx(J_hand, rel=1e-12)


def test_hinge_mode_of_rigid_outboard_has_the_ratio_frequency(baseline):
    # Make the beams 1e5 x stiffer and the other hinge rigid: the lowest mode is the rigid
    # outboard part turning on the hinge spring, f = r_J f0 sqrt(J_card / J_discrete) with the
    # exact lumping excess J_discrete - J_card = n m h^2 L / 6 (see above). Remaining: the
    # flexibility of the 1e5 x stiffer beams, which lowers f in proportion to 1 / stiffening
    # (measured -10 %, -1.2 %, -0.13 % at 1e3, 1e4, 1e5): tolerance 0.3 %.
    stiff = tuple(dataclasses.replace(c, ei_out=c.ei_out * 1e5, ei_in=c.ei_in * 1e5, gj=c.gj * 1e5) for c in baseline.components)
    base = dataclasses.replace(baseline, components=stiff)
    k = hinge_stiffnesses(base)
    for h, ratio in enumerate((1.05, 1.15)):
        ks = [1e9, 1e9]
        ks[h] = k[h]
        st = build_structure(base.with_hinge_stiffness(ks))
        f = linearize(st).frequencies_hz[0]
        J_card = hinge_inertia(base, h)
        J_discrete = J_card + (2 - h) * 0.35 * (0.75 / 8) ** 2 * 0.75 / 6
        assert f == pytest.approx(ratio * 4.5 * math.sqrt(J_card / J_discrete), rel=3e-3)


def test_cubic_hinge_torque_sign_and_beta(baseline):
    # Exact rigid rotation of everything outboard of hinge 1 by theta: only the hinge spring is
    # strained, so the generalized force on the hinge coordinate is -(k theta + beta kbar3 theta^3)
    kbar3 = 400.0
    card = dataclasses.replace(
        baseline, hinges=(dataclasses.replace(baseline.hinges[0], cubic_stiffness=kbar3), baseline.hinges[1])
    ).with_configuration(fold_deg=20.0)
    k = hinge_stiffnesses(card)[0]
    for beta in (1.0, 0.5):
        st = build_structure(card, beta=beta, n_elements=4)
        geo = st.geometry
        for theta in (0.2, -0.35):
            Rt = rotation_x(theta)
            x = np.zeros(st.n_ode2)
            tangent = np.zeros(st.n_ode2)
            for i in np.flatnonzero(geo.component > 0):
                j = st.ode2_index[i]
                rel = geo.r0[i] - geo.tips[0]
                x[j : j + 3] = Rt @ rel - rel
                x[j + 3 : j + 6] = st.node_frames[i].T @ np.array([theta, 0.0, 0.0])
                tangent[j : j + 3] = np.cross([1.0, 0.0, 0.0], Rt @ rel)
                tangent[j + 3 : j + 6] = st.node_frames[i].T @ np.array([1.0, 0.0, 0.0])
            gen_force = tangent @ tangent_residual(st, x)
            expected = -(k * theta + beta * kbar3 * theta**3)
            # beams undergo an exact rigid motion: residual zero to round-off (EA ~ 1e8 N)
            assert gen_force == pytest.approx(expected, rel=1e-7, abs=1e-9 * k)


def test_euler_parameter_flavour_has_the_same_frequencies(baseline, zfold30):
    _, fo = zfold30
    ep = build_structure(baseline.with_configuration(fold_deg=30.0), flavour="ep")
    f_ep = linearize(ep).frequencies_hz
    # same elements, different rotation parametrization; Exudyn differentiates the EP system
    # numerically (measured 2.3e-5 relative), so agreement to 1e-4
    np.testing.assert_allclose(f_ep[:10], fo.frequencies_hz[:10], rtol=1e-4)


def test_reference_geometry_and_exact_poses(zfold30):
    st, _ = zfold30
    geo = st.geometry
    phi = math.radians(30.0)
    # component 2 rises at +phi, component 3 comes back to level (Z-fold: signs +1, -1)
    np.testing.assert_allclose(geo.fold_angles, [0.0, phi, 0.0], atol=1e-15)
    np.testing.assert_allclose(geo.tips[1] - geo.tips[0], 0.75 * np.array([0, math.cos(phi), math.sin(phi)]), atol=1e-14)
    assert geo.axis_x == pytest.approx((0.25 + 0.20) * 0.18, rel=1e-14)  # x_S = (0.25 - eps_A) c
    pos, frames = set_tangent_state(st, np.zeros(st.n_ode2))
    np.testing.assert_allclose(pos, geo.r0, atol=1e-14)
    np.testing.assert_allclose(frames, geo.R0, atol=1e-14)
