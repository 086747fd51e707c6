"""Descriptor assembly (Eq. 18-21, 35): second-order form, exact derivatives, reductions."""
import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla

from _descriptor_models import match_distance, random_primitives
from analyses.descriptor import (PRIMITIVE_NAMES, assemble, primitive_derivative, project_wake,
                                 speed_derivative, truncate_structure)
from analyses.errors import AnalysisInputError


def test_descriptor_residual_equals_input_output_realization():
    # Independent reference: Eq. (18a-b) with the speed factors of Eq. (19) and
    # M_s q'' + C_s q' + K_s q = Q_a, evaluated term by term (no Eq. 20 algebra).
    p = random_primitives(3)
    rng = np.random.default_rng(1)
    U = 1.7
    q, v, acc = (rng.standard_normal(p.n_q) for _ in range(3))
    z, zdot = rng.standard_normal(p.n_w), rng.standard_normal(p.n_w)
    un, undot = U * p.Nq1 @ q + p.Nv @ v, U * p.Nq1 @ v + p.Nv @ acc   # Eq. (13), N_q = U Nq1
    Qa = U * p.C1 @ z + U * p.D1 @ un + p.Ddot1 @ undot
    ref_v = p.Ms @ acc + p.Cs @ v + p.Ks @ q - Qa
    ref_z = zdot - (U * p.A1 @ z + U * p.B1 @ un)
    pen = assemble(p, U)
    x, xdot = np.r_[q, v, z], np.r_[v, acc, zdot]
    r = pen.E @ xdot - pen.L @ x
    b = pen.blocks
    scale = np.abs(pen.L).max() * np.abs(x).max()
    # pure rounding: a few hundred flops per entry, 1e-13 relative is generous
    assert np.max(np.abs(r[b.slice("q")])) <= 1e-13 * scale
    assert np.max(np.abs(r[b.slice("v")] - ref_v)) <= 1e-13 * scale
    assert np.max(np.abs(r[b.slice("wake")] - ref_z)) <= 1e-13 * scale


def test_speed_derivative_is_exact():
    # E, L are quadratic polynomials in U, so a central difference is exact up to rounding
    p = random_primitives(0)
    U, h = 1.3, 1e-3
    dE, dL = speed_derivative(p, U)
    fdE = (assemble(p, U + h).E - assemble(p, U - h).E) / (2 * h)
    fdL = (assemble(p, U + h).L - assemble(p, U - h).L) / (2 * h)
    assert np.max(np.abs(dE - fdE)) <= 1e-10
    # rounding: eps * max|L| / h ~ 1e-16 * 1e2 / 1e-3
    assert np.max(np.abs(dL - fdL)) <= 1e-9 * np.abs(dL).max()


def test_primitive_derivative_matches_central_difference():
    # every term of Eq. (20-21) is at most bilinear in the primitives: central differences
    # of a quadratic in the step are exact up to rounding
    p = random_primitives(0)
    rng = np.random.default_rng(7)
    dP = {name: rng.standard_normal(getattr(p, name).shape) for name in PRIMITIVE_NAMES}
    U, h = 0.9, 1e-4
    dE, dL = primitive_derivative(p, U, dP)

    def shifted(s):
        return dataclasses.replace(p, **{k: getattr(p, k) + s * d for k, d in dP.items()})

    pp, pm = assemble(shifted(h), U), assemble(shifted(-h), U)
    assert np.max(np.abs(dE - (pp.E - pm.E) / (2 * h))) <= 1e-8 * np.abs(dE).max()
    assert np.max(np.abs(dL - (pp.L - pm.L) / (2 * h))) <= 1e-8 * np.abs(dL).max()


def test_full_basis_wake_projection_preserves_spectrum():
    # W^H V = I with square V: a similarity of the wake block, eigenvalues are invariant
    p = random_primitives(2)
    rng = np.random.default_rng(3)
    V = rng.standard_normal((p.n_w, p.n_w)) + np.eye(p.n_w) * 3
    W = np.linalg.inv(V).conj().T
    pr = project_wake(p, V, W)
    a = sla.eigvals(assemble(p, 1.1).L, assemble(p, 1.1).E)
    b = sla.eigvals(assemble(pr, 1.1).L, assemble(pr, 1.1).E)
    # conditioning of the wake (transport chain) eigenvalues limits agreement; 1e-6 abs on |lam|~20
    assert match_distance(a, b) <= 1e-6
    # the structural direct blocks are untouched (Eq. 35: only A1, B1, C1 transform)
    assert np.array_equal(pr.D1, p.D1) and np.array_equal(pr.Nv, p.Nv)


def test_wake_projection_rejects_non_biorthogonal_bases():
    p = random_primitives(2)
    V = np.eye(p.n_w)[:, :4]
    with pytest.raises(AnalysisInputError, match="biorthogonal"):
        project_wake(p, V, 2 * V)


def test_truncation_removes_exactly_the_decoupled_modes():
    # coordinates 4 and 5 are decoupled from the aerodynamics and the rest of the structure,
    # so dropping them removes exactly their 4 structural eigenvalues
    p = random_primitives(4)
    mask = np.ones(p.n_q)
    mask[4:] = 0
    outer = np.outer(mask, mask)
    Ms = p.Ms * outer + np.diag(1 - mask)
    Ks = p.Ks * outer + np.diag([0, 0, 0, 0, 30.0, 40.0])
    Cs = p.Cs * outer + np.diag([0, 0, 0, 0, 0.1, 0.2])
    p = dataclasses.replace(p, Ms=Ms, Ks=Ks, Cs=Cs, C1=p.C1 * mask[:, None], D1=p.D1 * mask[:, None],
                            Ddot1=p.Ddot1 * mask[:, None], Nq1=p.Nq1 * mask, Nv=p.Nv * mask,
                            partitions={"J": [3], "X": [5]})
    t = truncate_structure(p, r_s=3, retain=("J",))
    assert t.n_q == 4 and t.partitions["J"].tolist() == [3] and t.partitions["X"].size == 0
    U = 1.2
    full = sla.eigvals(assemble(p, U).L, assemble(p, U).E)
    red = sla.eigvals(assemble(t, U).L, assemble(t, U).E)
    dropped = np.concatenate([np.roots([1.0, 0.1, 30.0]), np.roots([1.0, 0.2, 40.0])])
    # eigenvalue conditioning of the wake chain: 1e-6 absolute
    assert match_distance(np.r_[red, dropped], full) <= 1e-6


def test_shape_error_names_block_and_expected_shape():
    p = random_primitives(0)
    with pytest.raises(AnalysisInputError, match=r"D1 has shape \(6, 11\), expected \(6, 12\)"):
        dataclasses.replace(p, D1=np.zeros((6, 11)))
    with pytest.raises(AnalysisInputError, match="partition 'J'"):
        dataclasses.replace(p, partitions={"J": [6]})
    with pytest.raises(AnalysisInputError, match="unknown primitive"):
        primitive_derivative(p, 1.0, {"Q": np.zeros((6, 6))})
