"""UVLM force element: attachment kinematics, pullback and node-state conversion.

References: the nonlinear attachment map ``zfold_mbs.plugin.stations.place_stations``
(exact poses), the linear attachment Jacobians J_force and P_out of the linear
model (the card's attachment through the plugin: ``card_attachment`` +
``attachment_maps``), finite differences of the exact map, and Exudyn's own node outputs.
"""
import numpy as np
import pytest

import exudyn as exu

from zfold_mbs.plugin.force_element import merge_maps, pullback, station_kinematics
from zfold_mbs.plugin.stations import place_stations
from zfold_mbs.coupling.card_wing import card_attachment
from zfold_mbs.plugin.linear import attachment_maps
from zfold_mbs.structure.basis import structural_model
from zfold_mbs.card import load_card
from zfold_mbs.structure.builder import build_structure

CARD = "models/zfold_baseline.toml"


@pytest.fixture(scope="module")
def model30():
    card = load_card(CARD).with_configuration(fold_deg=30.0)
    m = structural_model(card)
    return card, m, attachment_maps(card_attachment(m.structure), m.du_dq, m.dtheta_dq)


def test_ep_structure_has_the_lie_station_ordering(model30):
    # the attachment map indexes stations of the Lie-group model; the EP model used for
    # time integration must place the same stations at the same poses (round-off)
    card, m, _ = model30
    ep = build_structure(card, flavour="ep")
    p, R = ep.node_poses()
    assert np.array_equal(ep.geometry.component, m.stations.component)
    assert np.abs(p - m.stations.r0).max() < 1e-14
    assert np.abs(R - m.stations.R0).max() < 1e-14


def test_merged_kinematics_equal_place_stations(model30):
    # the vectorized placement must be the attachment map itself: same stations to round-off
    # on a deformed state (exact poses of a finite reduced-coordinate vector)
    card, m, att = model30
    rng = np.random.default_rng(3)
    q = 0.05 * rng.standard_normal(m.n_q)
    pos, frames = m.poses(q)
    ref = place_stations(att.maps, pos, frames)
    mm = merge_maps(att.maps)
    X, rho, _ = station_kinematics(mm, pos, frames)
    for s, placed in enumerate(ref):
        for key in ("corners", "vertices", "collocation", "force_points"):
            assert np.abs(mm.take(X, s, key) - getattr(placed, key)).max() < 1e-13


def test_compiled_station_kinematics_equal_the_numpy_map(model30):
    """The time step's one-loop (numba) attachment map against the numpy expression it replaces,
    on a deformed state with large element rotations (0.3 rad scale: the Rodrigues and log
    branches away from their small-angle series) and at the reference pose (the series
    branches): positions, lever arms and velocities to round-off."""
    card, m, att = model30
    rng = np.random.default_rng(7)
    mm = merge_maps(att.maps)
    for scale in (0.3, 0.0):
        pos, frames = m.poses(scale * rng.standard_normal(m.n_q))
        v = rng.standard_normal(pos.shape)
        w = rng.standard_normal(pos.shape)
        ref = station_kinematics(mm, pos, frames, v, w)
        fast = station_kinematics(mm, pos, frames, v, w, compiled=True)
        for a, b in zip(fast, ref):
            assert a.shape == b.shape
            assert np.abs(a - b).max() <= 1e-14 * np.abs(b).max()
        X, rho, V = station_kinematics(mm, pos, frames, compiled=True)
        assert V is None and np.abs(X - ref[0]).max() <= 1e-14 * np.abs(ref[0]).max()


def test_station_velocity_is_the_time_derivative_of_the_map(model30):
    # v = (1-a) v_a + a v_b + omega(s) x rho against a central difference of the exact
    # map along q(t) = t qdot; O(h^2) truncation with h = 1e-6 leaves ~1e-10 m/s
    card, m, att = model30
    rng = np.random.default_rng(4)
    q0 = 0.03 * rng.standard_normal(m.n_q)
    qd = rng.standard_normal(m.n_q)
    mm = merge_maps(att.maps)
    h = 1e-6
    Xp, _, _ = station_kinematics(mm, *m.poses(q0 + h * qd))
    Xm, _, _ = station_kinematics(mm, *m.poses(q0 - h * qd))
    fd = (Xp - Xm) / (2 * h)
    # node velocities and global angular velocities by central differences of the node poses
    pp, Rp = m.poses(q0 + h * qd)
    pm, Rm = m.poses(q0 - h * qd)
    p0, R0 = m.poses(q0)
    v = (pp - pm) / (2 * h)
    W = np.einsum("nij,nkj->nik", (Rp - Rm) / (2 * h), R0)  # R' R^T = hat(omega)
    w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], -1)
    _, _, V = station_kinematics(mm, p0, R0, v, w)
    # the interpolated angular velocity differs from d/dt R(s) by O(|rel rotation| |omega|),
    # second order in the element's relative rotation (0.05 rad scale -> < 1e-3 relative)
    assert np.abs(V - fd).max() < 2e-3 * np.abs(fd).max()


def test_pullback_is_the_transpose_of_the_attachment_jacobian(model30):
    # virtual work: sum_i du_i.f_i + dth_i.m_i = sum_p dX_p.F_p for every q, i.e. the
    # generalized force of the node loads equals J_force^T F (and P_out f for F = f n)
    card, m, att = model30
    mm = merge_maps(att.maps)
    X, rho, _ = station_kinematics(mm, m.stations.r0, m.stations.R0)
    fp = np.concatenate([np.arange(mm.slices[(s, "force_points")][0].start, mm.slices[(s, "force_points")][0].stop)
                         for s in range(len(att.maps))])
    rng = np.random.default_rng(5)
    f = rng.standard_normal(att.lattice.n_panels)
    F = f[:, None] * att.lattice.normals
    nf, nm = pullback(m.stations.r0.shape[0], mm.a[fp], mm.b[fp], mm.alpha[fp], rho[fp], F)
    Q = np.einsum("niq,ni->q", m.du_dq, nf) + np.einsum("niq,ni->q", m.dtheta_dq, nm)
    Q_ref = att.P_out @ f
    assert np.abs(Q - Q_ref).max() < 1e-12 * np.abs(Q_ref).max()
    # resultant force and moment about the origin are preserved exactly
    assert np.allclose(nf.sum(0), F.sum(0), atol=1e-13)
    M_nodes = np.cross(m.stations.r0, nf).sum(0) + nm.sum(0)
    assert np.allclose(M_nodes, np.cross(X[fp], F).sum(0), atol=1e-12)


def test_node_state_matches_exudyn_outputs():
    # EP coordinates -> positions, frames, velocities, global angular velocities, against
    # Exudyn's node outputs on a state with finite rotations and rates
    from zfold_mbs.simulation.manoeuvre import InitialState
    from zfold_mbs.simulation.run import RunSettings, Simulation

    card = load_card(CARD).with_configuration(fold_deg=20.0)
    rng = np.random.default_rng(6)
    sim = Simulation(card, RunSettings(speed=0.0, duration=0.01, dt=0.01,
                                       initial=InitialState("mode", q=np.zeros(11), qdot=rng.standard_normal(11))))
    mbs, st = sim.structure.mbs, sim.structure
    cfg = exu.ConfigurationType.Initial
    c = np.asarray(mbs.systemData.GetODE2Coordinates(cfg))
    c_t = np.asarray(mbs.systemData.GetODE2Coordinates_t(cfg))
    pos, R, v, w = sim.node_state(c, c_t)
    p_ex, R_ex = st.node_poses(cfg)
    v_ex = np.array([mbs.GetNodeOutput(int(n), exu.OutputVariableType.Velocity, configuration=cfg) for n in st.nodes])
    w_ex = np.array([mbs.GetNodeOutput(int(n), exu.OutputVariableType.AngularVelocity, configuration=cfg)
                     for n in st.nodes])
    assert np.abs(pos - p_ex).max() < 1e-14
    assert np.abs(R - R_ex).max() < 1e-14
    assert np.abs(v - v_ex).max() < 1e-12 * max(1.0, np.abs(v_ex).max())
    assert np.abs(w - w_ex).max() < 1e-12 * max(1.0, np.abs(w_ex).max())
    # the node states the force element is driven with are the plugin's reading of Exudyn's
    # node outputs (node frames, carrier-node order = station order)
    from zfold_mbs.plugin import node_states

    ns, ref = sim.node_states(c, c_t), node_states(mbs, sim.attachment, cfg)
    assert np.abs(ns.frames - ref.frames).max() < 1e-14
    assert np.abs(ns.positions - ref.positions).max() < 1e-14
    assert np.abs(ns.omegas - ref.omegas).max() < 1e-12 * max(1.0, np.abs(ref.omegas).max())
    # and the initial rates are those of the linear mode: du' = du_dq qdot at the reference
    qd = np.asarray(sim.settings.initial.qdot)
    assert np.abs(v - sim.model.du_dq @ qd).max() < 1e-12 * np.abs(v).max()
    assert np.abs(w - sim.model.dtheta_dq @ qd).max() < 1e-12 * np.abs(w).max()
