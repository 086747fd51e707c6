"""Public API of the Exudyn plugin: placement, frames, and one-line errors on bad input.

Reference for the placement: the lattice that ``aero.lattice.build_lattice`` makes
from the surface's own chart (the attachment must reproduce the planform exactly
at the reference configuration, for any carrier pose, sweep and spacing).
"""
import importlib.util
import pathlib
import re
import sys

import numpy as np
import pytest

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.utilities import RigidBodyInertia

from aero.lattice import Surface, build_lattice
from zfold_mbs.errors import InputError
from zfold_mbs.plugin import (LiftingSurface, SurfaceAttachment, attach_surfaces, attachment_maps, body,
                              linear_model, linearize_structure, marker, node)
from zfold_mbs.plugin.time_domain import register_force_element, solve_dynamic


def _rigid_wing(rotation=np.eye(3), node_type=exu.NodeType.RotationEulerParameters):
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    inertia = RigidBodyInertia(mass=2.0, inertiaTensor=np.diag([1.0, 0.5, 1.2]), com=[0.1, 0.0, 0.0],
                               inertiaTensorAtCOM=True)
    b = mbs.CreateRigidBody(inertia=inertia, referencePosition=[0.3, 1.0, 0.2], referenceRotationMatrix=rotation,
                            nodeType=node_type, returnDict=True)
    return sc, mbs, b


def test_attached_lattice_reproduces_the_planform():
    """Swept, tip-clustered surface carried by a marker and a body point of a rotated rigid body."""
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])      # body frame turned 90 deg
    sc, mbs, b = _rigid_wing(R)
    surf = LiftingSurface(root_leading_edge=(0.0, 0.0, 0.2), span=(0.4, 2.0, 0.0), chord=0.8, chord_panels=3,
                          span_panels=5, span_spacing="tip")
    # root and tip of the axis at 30 % chord, expressed in the body frame
    p_root = np.array([0.24, 0.0, 0.2])
    p_tip = p_root + np.array([0.4, 2.0, 0.0])
    ref = np.array([0.3, 1.0, 0.2])
    mk = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=b["bodyNumber"], localPosition=list(R.T @ (p_root - ref))))
    att = attach_surfaces(mbs, SurfaceAttachment(surf, (marker(mk), body(b["bodyNumber"], R.T @ (p_tip - ref)))))
    expected = build_lattice([Surface(surf.chart, 3, 5)])
    np.testing.assert_allclose(att.lattice.corners[0], expected.corners[0], atol=1e-12)
    np.testing.assert_allclose(att.lattice.vertices[0], expected.vertices[0], atol=1e-12)
    np.testing.assert_allclose(att.lattice.collocation, expected.collocation, atol=1e-12)
    np.testing.assert_allclose(att.eta, [0.0, 1.0], atol=1e-12)
    assert att.axis_x[0] == pytest.approx(0.24)
    # section frame: chordwise aft, in-plane towards the tip, normal up
    F = surf.frame
    np.testing.assert_allclose(F.T @ F, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(F[:, 2], [0.0, 0.0, 1.0], atol=1e-14)


def test_bad_surfaces_and_carriers_are_rejected_naming_the_key():
    with pytest.raises(InputError, match="chord"):
        LiftingSurface((0, 0, 0), (0, 1, 0), chord=0.0, chord_panels=2, span_panels=2)
    with pytest.raises(InputError, match="span_spacing"):
        LiftingSurface((0, 0, 0), (0, 1, 0), chord=1.0, chord_panels=2, span_panels=2, span_spacing="cos")
    with pytest.raises(InputError, match="parallel"):
        LiftingSurface((0, 0, 0), (1, 0, 0), chord=1.0, chord_panels=2, span_panels=2)
    surf = LiftingSurface((0, 0, 0), (0, 1, 0), chord=1.0, chord_panels=2, span_panels=2)
    with pytest.raises(InputError, match="at least 2 carriers"):
        SurfaceAttachment(surf, (node(0),))
    sc, mbs, b = _rigid_wing()
    point = mbs.AddNode(eii.NodePoint(referenceCoordinates=[0.0, 0.5, 0.0]))
    with pytest.raises(InputError, match="not a rigid"):
        attach_surfaces(mbs, SurfaceAttachment(surf, (node(b["nodeNumber"], eta=0.0), node(point, eta=1.0))))
    with pytest.raises(InputError, match="increase strictly"):
        attach_surfaces(mbs, SurfaceAttachment(surf, (body(b["bodyNumber"], (0, 0.5, 0)), body(b["bodyNumber"]))))
    with pytest.raises(InputError, match="carrier body 99"):
        attach_surfaces(mbs, SurfaceAttachment(surf, (body(99), body(b["bodyNumber"]))))


def test_basis_options_are_checked():
    sc, mbs, b = _rigid_wing()
    surf = LiftingSurface((0.3, 0.0, 0.2), (0, 2.0, 0), chord=1.0, chord_panels=2, span_panels=2)
    att = attach_surfaces(mbs, SurfaceAttachment(surf, (body(b["bodyNumber"], (0, -1, 0)),
                                                        body(b["bodyNumber"], (0, 1, 0)))))
    n = b["nodeNumber"]
    with pytest.raises(InputError, match="at most one"):
        linearize_structure(mbs, att, modes=2, coordinates=[(n, 2)])
    with pytest.raises(InputError, match="degrees of freedom"):
        linearize_structure(mbs, att, coordinates=[(n, 2)])        # a free body has 6
    with pytest.raises(InputError, match="groups"):
        linearize_structure(mbs, att, groups={"heave": ["nope"]})
    with pytest.raises(InputError, match="wake"):
        linear_model(mbs, att, density=1.2, wake=None)
    with pytest.raises(InputError, match="node Jacobians"):     # one carrier node (both carriers on b)
        attachment_maps(att, np.zeros((2, 3, 1)), np.zeros((2, 3, 1)))
    # the reference is the Initial configuration the surfaces were attached in
    c = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
    moved = c.copy()
    moved[2] += 0.01
    mbs.systemData.SetODE2Coordinates(list(moved), configuration=exu.ConfigurationType.Initial)
    with pytest.raises(InputError, match="attach the surfaces again"):
        linearize_structure(mbs, att)
    mbs.systemData.SetODE2Coordinates(list(c), configuration=exu.ConfigurationType.Initial)
    # a free rigid body: 6 modes, all rigid (zero stiffness), mass matrix of the body
    us = linearize_structure(mbs, att)
    assert us.n_q == 6
    np.testing.assert_allclose(us.frequencies_hz, 0.0, atol=1e-6)
    np.testing.assert_allclose(us.M_s, np.eye(6), atol=1e-9)       # mass-normalized modes


def test_time_domain_step_rule_is_enforced():
    sc, mbs, b = _rigid_wing()
    surf = LiftingSurface((0.3, 0.0, 0.2), (0, 2.0, 0), chord=1.0, chord_panels=2, span_panels=2)
    att = attach_surfaces(mbs, SurfaceAttachment(surf, (body(b["bodyNumber"], (0, -1, 0)),
                                                        body(b["bodyNumber"], (0, 1, 0)))))
    el = register_force_element(mbs, att, speed=10.0, density=1.2, dt=0.01, wake_rows=5)
    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps, ss.timeIntegration.endTime = 10, 0.2      # 0.02 s steps
    ss.timeIntegration.adaptiveStep = False
    ss.timeIntegration.verboseMode = 0
    ss.solution.file.write = False
    ss.show.computationTime, ss.show.statistics = False, False
    with pytest.raises(InputError, match="numberOfSteps"):
        solve_dynamic(mbs, el, ss)
    ss.timeIntegration.adaptiveStep = True
    with pytest.raises(InputError, match="adaptiveStep"):
        solve_dynamic(mbs, el, ss)
    # the raw pre-step function notices a wrong step size by itself and stops the run
    ss.timeIntegration.adaptiveStep = False
    try:
        mbs.SolveDynamic(ss, showHints=False)
    except Exception:  # noqa: BLE001 - Exudyn reports the stopped run its own way
        pass
    with pytest.raises(RuntimeError, match="fixed structural steps"):
        el.check()
    with pytest.raises(InputError, match="wake_rows"):
        register_force_element(mbs, att, speed=10.0, density=1.2, dt=0.01, wake_rows=0)


def test_docs_snippet_runs_on_the_typical_section():
    """docs/plugin.md's code, run on examples/plugin_typical_section.py's MainSystem (AR 10): it finds
    the example's flutter speed (same model, attached a second time) and runs the user's solver."""
    root = pathlib.Path(__file__).resolve().parents[3]
    spec = importlib.util.spec_from_file_location("plugin_typical_section_docs", root / "examples"
                                                  / "plugin_typical_section.py")
    ex = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = ex
    spec.loader.exec_module(ex)
    code = re.search(r"```python\n(.*?)```", (root / "docs" / "plugin.md").read_text(), re.S).group(1)
    ts = ex.build(10, span_panels=10)
    ns = {"mbs": ts.mbs, "b": ts.body, "node": ts.node}
    exec(compile(code, "docs/plugin.md", "exec"), ns)
    reference = ex.flutter_trend((10,))[10].flutter_speed
    assert ns["result"].flutter_speed == pytest.approx(reference, rel=1e-9)
    assert ns["element"].steps == 100 and ns["element"].error is None
    # the same run as the example's free response (same model, settings and start): same loads
    _, _, el = ex.free_response(10, 0.95 * reference, 100)
    f_doc, f_ex = ns["element"].histories()["force"], el.histories()["force"]
    assert np.abs(f_ex).max() > 1.0
    np.testing.assert_allclose(f_doc, f_ex, rtol=0, atol=1e-9 * np.abs(f_ex).max())


def test_bare_integers_are_node_carriers():
    """A plain int (or numpy integer, or Exudyn NodeIndex) in ``carriers`` is node(n); it is
    never read as a body or marker number."""
    surf = LiftingSurface((0, 0, 0), (0, 2.0, 0), chord=1.0, chord_panels=2, span_panels=2)
    sa = SurfaceAttachment(surf, [3, np.int64(4), exu.NodeIndex(5)])
    assert sa.carriers == (node(3), node(4), node(5))
    sc, mbs, b = _rigid_wing()
    n0 = b["nodeNumber"]
    n1 = mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=[0.3, 2.0, 0.2, 1.0, 0.0, 0.0, 0.0]))
    surf = LiftingSurface((0.0, 1.0, 0.2), (0, 1.0, 0), chord=1.0, chord_panels=2, span_panels=2)
    bare = attach_surfaces(mbs, SurfaceAttachment(surf, (int(n0), int(n1))))
    explicit = attach_surfaces(mbs, SurfaceAttachment(surf, (node(n0), node(n1))))
    np.testing.assert_array_equal(bare.nodes, [int(n0), int(n1)])
    np.testing.assert_allclose(bare.r0, explicit.r0, rtol=0, atol=0)
    np.testing.assert_allclose(bare.offsets, explicit.offsets, rtol=0, atol=0)
    np.testing.assert_allclose(bare.eta, [0.0, 1.0], atol=1e-15)
