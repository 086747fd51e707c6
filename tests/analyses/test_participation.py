"""Participation (Eq. 33) and energy shares (Eq. 34)."""
import dataclasses

import numpy as np
import pytest

from _descriptor_models import random_primitives
from analyses.descriptor import assemble
from analyses.eigen import eig_dense
from analyses.errors import AnalysisInputError
from analyses.participation import energy_shares, participation, state_groups


def _soft_hinge_prims():
    # coordinates 0..4 elastic (omega 1..5 rad/s), 5 a hinge with omega ~ 0.2 rad/s,
    # weakly inertia-coupled (0.02) to the elastic coordinates; aerodynamics as in the random set
    p = random_primitives(1)
    n = p.n_q
    Ms = np.eye(n)
    Ms[5, :5] = Ms[:5, 5] = 0.02
    Ks = np.diag([1.0, 4.0, 9.0, 16.0, 25.0, 0.04])
    return dataclasses.replace(p, Ms=Ms, Ks=Ks, Cs=0.002 * Ks + 0.002 * Ms,
                               partitions={"B": np.arange(5), "J": [5]}), Ks


def test_chi_partitions_unity_and_shares_sum_to_one():
    p = random_primitives(1)
    pen = assemble(p, 1.5)
    r = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.5)
    groups = state_groups(p.blocks, {"A": [0, 1, 2], "B": [3, 4], "C": [5]})
    for j in range(len(r)):
        s = participation(pen.E, r.right[:, j], r.left[:, j], groups)
        # the groups cover every state, so sum chi = u^H v = w^H E v = 1 (Eq. 22) to rounding
        assert abs(s.values.sum() - 1.0) <= 1e-10
        assert abs(s.shares.sum() - 1.0) <= 1e-14


def test_participation_invariant_under_eq22_rescaling_and_eq79_phase():
    p = random_primitives(1)
    pen = assemble(p, 1.5)
    r = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.5)
    groups = state_groups(p.blocks, {"A": [0, 1, 2], "B": [3, 4, 5]})
    a = 2.5 * np.exp(0.7j)
    s0 = participation(pen.E, r.right[:, 0], r.left[:, 0], groups)
    s1 = participation(pen.E, a * r.right[:, 0], r.left[:, 0] / np.conj(a), groups)
    assert np.max(np.abs(s0.shares - s1.shares)) <= 1e-14
    assert np.max(np.abs(s0.values - s1.values)) <= 1e-13


def test_soft_hinge_dominates_its_own_mode():
    p, Ks = _soft_hinge_prims()
    U = 0.05  # low speed: the aerodynamic share grows with U (wake 2 % at U = 0.1, 6 % at 0.3)
    pen = assemble(p, U)
    r = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.05)
    j = int(np.argmin(np.abs(r.eigenvalues - 0.2j)))
    groups = state_groups(p.blocks, p.partitions)
    s = participation(pen.E, r.right[:, j], r.left[:, j], groups).as_dict()
    # leakage into the elastic block is second order in the 2 % coupling (~1e-4) and the
    # wake share ~1e-3 at this speed; > 0.99 leaves margin while failing for any elastic mode
    assert s["J"] > 0.99
    KB, KJ = np.diag(np.r_[np.diag(Ks)[:5], 0.0]), np.diag([0, 0, 0, 0, 0, Ks[5, 5]])
    q = r.right[pen.blocks.slice("q"), j]
    e = energy_shares(q, {"B": KB, "J": KJ})
    assert abs(e.shares.sum() - 1.0) <= 1e-14
    assert e.as_dict()["J"] > 0.99
    # and an elastic mode (omega ~ 3) puts almost no energy in the hinge
    k = int(np.argmin(np.abs(r.eigenvalues.imag - 3.0)))
    e3 = energy_shares(r.right[pen.blocks.slice("q"), k], {"B": KB, "J": KJ}).as_dict()
    assert e3["J"] < 0.01


def test_energy_shares_analytic():
    # q = (1, 1j): U_a = 1/2 * 1 * |1|^2, U_b = 1/2 * 3 * |1j|^2 -> shares 1/4, 3/4
    e = energy_shares(np.array([1.0, 1j]), {"a": np.diag([1.0, 0.0]), "b": np.diag([0.0, 3.0])})
    assert np.allclose(e.values, [0.5, 1.5], rtol=0, atol=1e-15)
    assert np.allclose(e.shares, [0.25, 0.75], rtol=0, atol=1e-15)
    with pytest.raises(AnalysisInputError, match="stiffness 'a' has shape"):
        energy_shares(np.ones(2), {"a": np.eye(3)})
    with pytest.raises(AnalysisInputError, match="reserved"):
        state_groups(random_primitives(0).blocks, {"wake": [0]})
