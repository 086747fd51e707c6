"""The card-built Z-fold wing as one user of the plugin API.

Reference: the card path, ``zfold_mbs.coupling.primitives.coupled_model``: the plugin's
attachment and ``linear_model`` fed with the card's own structural model (its
Lie-group linearization and basis, analytic station Jacobians from the component
basis vectors). The generic plugin path gets the same primitives from the card's
Exudyn MainSystem alone: ``card_surfaces`` + ``attach_surfaces`` +
``linear_model(basis=Phi)``, with Exudyn's own linearization and finite-difference
node Jacobians of Lie-group nodes (folded components: the reference node rotations
are far from identity).
Tolerance 1e-8 relative: the central differences (step 1e-6) are exact to
about 1e-10 here (measured 1e-10 on N_q1).
"""
import numpy as np
import pytest

from analyses.descriptor import PRIMITIVE_NAMES
from zfold_mbs.card import load_card
from zfold_mbs.coupling.primitives import coupled_model, wake_settings
from zfold_mbs.plugin import attach_surfaces, linear_model
from zfold_mbs.coupling.card_wing import card_surfaces


@pytest.mark.parametrize("fold_deg", [0.0, 30.0])
def test_plugin_reproduces_the_card_primitives(fold_deg):
    card = load_card("models/zfold_baseline.toml").with_configuration(fold_deg=fold_deg, offset=-0.25)
    cm = coupled_model(card, reduce=False)
    sm = cm.structure
    st = sm.structure
    att = attach_surfaces(st.mbs, card_surfaces(st), mirror=card.air.symmetry_plane)
    lm = linear_model(st.mbs, att, density=card.air.density, wake=wake_settings(card), basis=sm.Phi,
                      labels=sm.labels, damping=sm.C_s)     # the card's modal damping is not in Exudyn's D
    for k in range(card.n_components):
        np.testing.assert_allclose(att.lattice.corners[k], cm.attached.lattice.corners[k], rtol=0, atol=1e-13)
    for name in PRIMITIVE_NAMES:
        a, b = getattr(cm.full, name), getattr(lm.full, name)
        assert np.abs(a - b).max() <= 1e-8 * np.abs(a).max(), name
    np.testing.assert_allclose(lm.structure.du_dq, sm.du_dq, rtol=0, atol=1e-8 * np.abs(sm.du_dq).max())
    np.testing.assert_allclose(lm.structure.dtheta_dq, sm.dtheta_dq, rtol=0, atol=1e-8 * np.abs(sm.dtheta_dq).max())


def test_plugin_force_element_equals_the_bare_element_on_beam_stations():
    """Time domain: the plugin's force element on the card's Euler-parameter MainSystem (Exudyn's
    node outputs -> station map -> UVLM step -> pullback to the nodes), as the card simulation
    uses it, gives the loads of the bare UVLM force element stepped directly on the beam-station
    poses with the maps of the Lie-group system the linear model is attached to, here three steps
    at the reference state at 2 deg incidence (lift builds up). Round-off: 1e-12 relative."""
    import exudyn as exu

    from zfold_mbs.plugin.force_element import UVLMForceElement
    from zfold_mbs.plugin import node_states
    from zfold_mbs.coupling.card_wing import card_attachment
    from zfold_mbs.plugin.time_domain import PluginForceElement
    from zfold_mbs.structure.basis import structural_model
    from zfold_mbs.structure.builder import build_structure

    card = load_card("models/zfold_baseline.toml").with_configuration(fold_deg=20.0, offset=-0.25)
    model = structural_model(card)
    ep = build_structure(card, flavour="ep")
    fs = 5.0 * np.array([np.cos(0.035), 0.0, np.sin(0.035)])
    lie = card_attachment(model.structure)
    bare = UVLMForceElement(lie, lie.n_stations, fs, 0.02, card.air.density, 10)
    att = card_attachment(ep)
    plug = PluginForceElement(ep.mbs, att, fs, card.air.density, 0.02, 10)
    ep.mbs.Assemble()
    ns = node_states(ep.mbs, att, exu.ConfigurationType.Initial)
    zero = np.zeros_like(model.stations.r0)
    for _ in range(3):
        ref = bare.step(model.stations.r0, model.stations.R0, zero, zero)
        F, M, _ = plug.loads_at(ns)
    assert np.abs(ref.node_forces[:, 2]).sum() > 1e-3              # a real load
    # card_attachment: carrier node i is beam station i on both systems
    np.testing.assert_allclose(F, ref.node_forces, rtol=0, atol=1e-12 * np.abs(ref.node_forces).max())
    np.testing.assert_allclose(M, ref.node_moments, rtol=0, atol=1e-12 * np.abs(ref.node_moments).max())


def test_card_stations_ride_on_their_nodes_and_the_fast_paths_keep_the_general_formulas():
    """The card's stations are its beam nodes (structural axis, d_i = 0, one station per node), so
    the station map and pullback take their direct paths; against the general formulas of
    ``zfold_mbs.plugin.attach`` (indexing through station_node, lever arms R_n d_i) on a random
    state they agree to round-off."""
    from zfold_mbs.plugin import NodeStates, station_states
    from zfold_mbs.coupling.card_wing import card_attachment
    from zfold_mbs.structure.builder import build_structure
    from scipy.spatial.transform import Rotation

    card = load_card("models/zfold_baseline.toml").with_configuration(fold_deg=30.0, offset=-0.2)
    att = card_attachment(build_structure(card, flavour="ep"))
    assert att.one_per_node and att.on_nodes and not np.any(att.offsets)
    rng = np.random.default_rng(7)
    n = att.nodes.size
    ns = NodeStates(rng.standard_normal((n, 3)), Rotation.random(n, random_state=8).as_matrix(),
                    rng.standard_normal((n, 3)), rng.standard_normal((n, 3)))
    j = att.station_node
    arm = np.einsum("nij,nj->ni", ns.frames[j], att.offsets)
    ref = (ns.positions[j] + arm, ns.frames[j] @ att.axes, ns.velocities[j] + np.cross(ns.omegas[j], arm), ns.omegas[j])
    for a, b in zip(station_states(att, ns), ref):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-15 * max(1.0, np.abs(b).max()))
    f, m = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    F_ref, M_ref = np.zeros((n, 3)), np.zeros((n, 3))
    np.add.at(F_ref, j, f)
    np.add.at(M_ref, j, m + np.cross(arm, f))
    F, M = att.to_nodes(ns.frames, f, m)
    np.testing.assert_allclose(F, F_ref, rtol=0, atol=1e-15)
    np.testing.assert_allclose(M, M_ref, rtol=0, atol=1e-15)
