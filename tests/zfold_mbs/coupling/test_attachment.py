"""Attachment map (Eq. 12-13, 16-17, 66-70): linear maps against finite differences of the
nonlinear map evaluated on exact Exudyn station poses, and work consistency of the pullback.

The maps are those of the card path: the card's surfaces attached to its Lie-group
MainSystem through the plugin (``card_attachment``) with the structural model's
analytic station Jacobians (``attachment_maps``), as ``coupled_model`` builds them."""
import numpy as np
import pytest

from zfold_mbs.coupling.card_wing import card_attachment
from zfold_mbs.plugin.linear import attachment_maps
from zfold_mbs.structure.basis import structural_model
from zfold_mbs.card import load_card

E_X = np.array([1.0, 0.0, 0.0])


def attach(sm):
    """The card path's attachment of a StructuralModel (station i = carrier node i)."""
    return attachment_maps(card_attachment(sm.structure), sm.du_dq, sm.dtheta_dq)


@pytest.fixture(scope="module")
def attached():
    card = load_card("models/zfold_baseline.toml").with_configuration(offset=-0.25, fold_deg=30.0)
    sm = structural_model(card)
    return sm, attach(sm)


def _fd(sm, att, k, h=1e-5):
    dq = np.zeros(sm.n_q)
    dq[k] = h
    lp = att.lattice_at(*sm.poses(dq))
    lm = att.lattice_at(*sm.poses(-dq))
    return lp, lm, h


def test_reference_placement_reproduces_lattice(attached):
    sm, att = attached
    lat0 = att.lattice_at(*sm.poses(np.zeros(sm.n_q)))
    # the nonlinear map at q = 0 is the reference lattice (round-off only)
    assert np.abs(lat0.collocation - att.lattice.collocation).max() < 1e-14
    assert np.abs(lat0.normals - att.lattice.normals).max() < 1e-14


def test_jacobians_and_normal_flow_equal_central_differences(attached):
    sm, att = attached
    # central differences with h = 1e-5 have truncation error O(h^2) ~ 1e-10 relative and
    # round-off ~ 1e-16 / 1e-5 = 1e-11: the 1e-6 tolerance of the issue has a wide margin.
    scale_J = np.abs(att.J_collocation).max()
    scale_N = np.abs(att.N_q1).max()
    for k in range(sm.n_q):
        lp, lm, h = _fd(sm, att, k)
        Jcp = (lp.collocation - lm.collocation) / (2 * h)
        Jfp = (lp.force_points - lm.force_points) / (2 * h)
        nq1 = (lp.normals @ E_X - lm.normals @ E_X) / (2 * h)     # u_n = n^T U e_x per unit U
        dn = (lp.normals - lm.normals) / (2 * h)
        assert np.abs(Jcp - att.J_collocation[:, :, k]).max() < 1e-6 * scale_J, sm.labels[k]
        assert np.abs(Jfp - att.J_force[:, :, k]).max() < 1e-6 * scale_J, sm.labels[k]
        assert np.abs(nq1 - att.N_q1[:, k]).max() < 1e-6 * scale_N, sm.labels[k]
        # N_v: the control-point velocity for qdot = e_k is J e_k; u_n changes by -n^T v_A
        assert np.allclose(att.N_v[:, k], -np.einsum("pi,pi->p", att.lattice.normals, Jcp),
                           atol=1e-6 * scale_J)
        # unit normals stay unit: dn is orthogonal to n
        assert np.abs(np.einsum("pi,pi->p", dn, att.lattice.normals)).max() < 1e-8


def test_virtual_work_of_the_pullback(attached):
    sm, att = attached
    rng = np.random.default_rng(1)
    f = rng.standard_normal(att.lattice.n_panels)          # panel normal forces [N]
    dq = rng.standard_normal(sm.n_q)
    F = f[:, None] * att.lattice.normals                      # F_p = f_p n_p (Eq. 15)
    dx = np.einsum("piq,q->pi", att.J_force, dq)
    # Q_a^T dq = sum_p F_p^T dx_p (Eq. 16), exact up to round-off
    lhs, rhs = (att.P_out @ f) @ dq, np.sum(F * dx)
    assert abs(lhs - rhs) < 1e-12 * np.sum(np.abs(F) * np.abs(dx))
    # and against the nonlinear map: virtual displacements from a central difference
    h = 1e-6
    xp = att.lattice_at(*sm.poses(h * dq)).force_points
    xm = att.lattice_at(*sm.poses(-h * dq)).force_points
    rhs_fd = np.sum(F * (xp - xm) / (2 * h))
    assert abs(lhs - rhs_fd) < 1e-6 * np.sum(np.abs(F) * np.abs(dx))


def test_offset_acts_only_through_lever_arms():
    """eps_A moves the structural axis, not the lattice; the moment about the axis of a
    panel force changes by exactly (Delta x_S) x F (Eq. 17)."""
    base = load_card("models/zfold_baseline.toml")
    a1 = attach(structural_model(base.with_configuration(offset=-0.10, fold_deg=0.0)))
    a2 = attach(structural_model(base.with_configuration(offset=-0.30, fold_deg=0.0)))
    assert np.abs(a1.lattice.collocation - a2.lattice.collocation).max() < 1e-15
    sm = structural_model(base.with_configuration(offset=-0.10, fold_deg=0.0))
    k = sm.index("T1")
    # a uniform pressure (f_p = A_p, F = f e_z at fold 0) has moment -(x_p - x_S) f about e_y;
    # its work on the torsion vector T1 is Q = sum_p theta_y(p) M_y(p)
    f = a1.lattice.areas.copy()
    c = base.components[0].chord
    m1 = (a1.P_out @ f)[k]
    m2 = (a2.P_out @ f)[k]
    # moment difference: the axis moved aft by 0.20 c, force F = f n (n = +z at fold 0):
    # M_y(x_S2) - M_y(x_S1) = sum f_p * (x_S2 - x_S1) * (twist rotation per unit q)
    th = np.array([sm.dtheta_dq[i, 1, k] for i in range(len(sm.stations.s))])
    # twist at each force point: linear between the component-1 stations; components 2, 3
    # (fold 0, along +y) follow the tip rigidly, which np.interp's end value reproduces
    idx = np.flatnonzero(sm.stations.component == 0)
    tw = np.interp(a1.lattice.force_points[:, 1], sm.stations.r0[idx, 1], th[idx])
    expected = np.sum(f * (0.20 * c) * tw)
    assert abs((m2 - m1) - expected) < 1e-10 * abs(expected)
