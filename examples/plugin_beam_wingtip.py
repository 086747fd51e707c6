"""A user-built Exudyn wing with a rigid folding wingtip on a hinge, UVLM attached through the plugin API.

The structure is what an Exudyn user would write by hand, no model card:

* an inboard wing: ``ObjectBeamGeometricallyExact`` elements on ``NodeRigidBodyEP``
  nodes along +y (node local x along the beam, local y forward, local z up),
  clamped at the root by an ``ObjectJointGeneric``; the section mass is lumped
  at the nodes as ``ObjectRigidBody`` point masses aft of the elastic axis
  (mass centre ``CG`` chords behind it), the rotary inertia stays in the beam;
* a rigid wingtip (``ObjectRigidBody``) on a hinge about the flight direction
  x at the beam tip (``ObjectJointGeneric`` with the x rotation free) and a
  hinge spring (``ObjectConnectorRigidBodySpringDamper``, rotational stiffness
  about x only).

Two lifting surfaces: the inboard one carried by every beam node (it bends and
twists with the beam), the tip one carried by two points of the wingtip body
(it moves rigidly with it). Half model with the mirror image (symmetric
motion). Structural coordinates: the lowest ``MODES`` modes of the constrained
system (``modes=...``).

Run ``python examples/plugin_beam_wingtip.py`` for the flutter analysis and a
short simulation just above the flutter speed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.utilities import RigidBodyInertia

from aero.linear import WakeSettings
from zfold_mbs.plugin import LiftingSurface, SurfaceAttachment, attach_surfaces, body, linear_model

CHORD, RHO = 1.0, 1.225                        # m, kg/m^3
SPAN_IN, SPAN_TIP = 4.0, 1.0                   # inboard beam and wingtip lengths [m]
AXIS, CG = 0.35, 0.10                          # elastic axis / chord, mass centre aft of it / chord
MASS, POLAR = 8.0, 0.6                         # kg/m, kg m (about the elastic axis)
EI_FLAP, EI_CHORD, GJ = 4.0e4, 1.0e6, 8.0e3    # N m^2
TIP_MASS, HINGE_STIFFNESS = 3.0, 4.0e3         # kg, N m/rad
MODES = 6
#: node frame of a beam along +y: columns (e_y, -e_x, e_z) = (beam axis, forward, up)
NODE_FRAME = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class WingWithTip:
    """system, mbs; beam_nodes (inboard, root to tip); tip_body, tip_node; hinge; attachment."""

    system: object
    mbs: object
    beam_nodes: tuple
    tip_body: int
    tip_node: int
    hinge: int
    attachment: object


def _ep(R: np.ndarray) -> list[float]:
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return [w, x, y, z]


def _node(mbs, position, R, lie: bool) -> int:
    if lie:
        return mbs.AddNode(eii.NodeRigidBodyRotVecLG(referenceCoordinates=list(position)
                                                      + list(Rotation.from_matrix(R).as_rotvec())))
    return mbs.AddNode(eii.NodeRigidBodyEP(referenceCoordinates=list(position) + _ep(R)))


def build(n_elements: int = 8, chord_panels: int = 6, span_panels: int = 12, tip_panels: int = 4,
          hinge_stiffness: float = HINGE_STIFFNESS, lie_group: bool = False,
          inboard_spacing: str = "uniform", tip_spacing: str = "tip") -> WingWithTip:
    """The Exudyn model and its two attached surfaces.

    ``lie_group``: Lie-group rotation-vector nodes (NodeRigidBodyRotVecLG) instead of Euler
    parameters; the same model in other coordinates (for linearization only: implicit time
    integration converges poorly with them)."""
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    x_ea = AXIS * CHORD
    h = SPAN_IN / n_elements
    nodes = [_node(mbs, [x_ea, i * h, 0.0], NODE_FRAME, lie_group) for i in range(n_elements + 1)]
    d = CG * CHORD
    section = exu.BeamSection()
    section.stiffnessMatrix = np.diag([1e9, 1e9, 1e9, GJ, EI_FLAP, EI_CHORD])
    section.massPerLength = 0.0                 # translational mass lumped at the nodes below
    i_axis = POLAR - MASS * d**2
    section.inertia = np.diag([i_axis, 1e-3 * POLAR, i_axis])
    for a, b in zip(nodes[:-1], nodes[1:]):
        mbs.AddObject(eii.ObjectBeamGeometricallyExact(nodeNumbers=[a, b], length=h, sectionData=section))
    for i, n in enumerate(nodes):
        m = MASS * h * (0.5 if i in (0, n_elements) else 1.0)
        rho = np.array([0.0, -d, 0.0])          # node local -y is aft
        J = m * (rho @ rho * np.eye(3) - np.outer(rho, rho))
        mbs.AddObject(eii.ObjectRigidBody(nodeNumber=n, mass=m, centerOfMass=list(rho),
                                          inertia=[J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]))
    ground = mbs.AddObject(eii.ObjectGround())
    # clamp: both marker frames are the global frame in the reference configuration
    mg = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=ground, localPosition=[x_ea, 0.0, 0.0]))
    mr = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nodes[0], localHT=exu.HT(rotation=NODE_FRAME.T)))
    mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[mg, mr], constrainedAxes=[1] * 6))
    # rigid wingtip: node at the hinge point, mass centre at mid tip span, CG aft of the axis
    tip_inertia = RigidBodyInertia(mass=TIP_MASS, com=[d, 0.5 * SPAN_TIP, 0.0], inertiaTensorAtCOM=True,
                                   inertiaTensor=TIP_MASS * np.diag([SPAN_TIP**2 / 12, CHORD**2 / 12,
                                                                     (SPAN_TIP**2 + CHORD**2) / 12]))
    tip = mbs.CreateRigidBody(inertia=tip_inertia, referencePosition=[x_ea, SPAN_IN, 0.0],
                              nodeType=(exu.NodeType.RotationRotationVector if lie_group
                                        else exu.NodeType.RotationEulerParameters), returnDict=True)
    ma = mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nodes[-1], localHT=exu.HT(rotation=NODE_FRAME.T)))
    mb = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=tip["bodyNumber"], localPosition=[0.0, 0.0, 0.0]))
    # joint frames: x = global x (flight direction) in both markers; the x rotation is free
    hinge = mbs.AddObject(eii.ObjectJointGeneric(markerNumbers=[ma, mb], constrainedAxes=[1, 1, 1, 0, 1, 1]))
    k6 = np.zeros((6, 6))
    k6[3, 3] = hinge_stiffness
    mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(markerNumbers=[ma, mb], stiffness=k6,
                                                            damping=np.zeros((6, 6))))
    inboard = LiftingSurface(root_leading_edge=(0.0, 0.0, 0.0), span=(0.0, SPAN_IN, 0.0), chord=CHORD,
                             chord_panels=chord_panels, span_panels=span_panels, span_spacing=inboard_spacing,
                             name="inboard")
    wingtip = LiftingSurface(root_leading_edge=(0.0, SPAN_IN, 0.0), span=(0.0, SPAN_TIP, 0.0), chord=CHORD,
                             chord_panels=chord_panels, span_panels=tip_panels, span_spacing=tip_spacing,
                             name="wingtip")
    b = tip["bodyNumber"]
    att = attach_surfaces(mbs, [SurfaceAttachment(inboard, carriers=tuple(nodes)),
                                SurfaceAttachment(wingtip, carriers=(body(b, (0.0, 0.0, 0.0)),
                                                                     body(b, (0.0, SPAN_TIP, 0.0))))],
                          mirror=True)
    return WingWithTip(system=system, mbs=mbs, beam_nodes=tuple(nodes), tip_body=b, tip_node=tip["nodeNumber"],
                       hinge=hinge, attachment=att)


def wake(chord_panels: int = 6, wake_chords: float = 12.0) -> WakeSettings:
    """Flat wake, rows one chordwise panel long, ``wake_chords`` long."""
    dx = CHORD / chord_panels
    return WakeSettings(int(round(wake_chords * CHORD / dx)), dx)


def model(w: WingWithTip, chord_panels: int = 6, modes: int = MODES):
    """Coupled linear model in the lowest ``modes`` modes of the constrained system."""
    return linear_model(w.mbs, w.attachment, density=RHO, wake=wake(chord_panels), modes=modes)


SWEEP = np.linspace(10.0, 60.0, 6)              # m/s


def analyse(lie_group: bool = False):
    """Build, linearize and run the flutter analysis: (WingWithTip, LinearModel, PluginFlutter)."""
    from zfold_mbs.plugin.flutter import flutter

    w = build(lie_group=lie_group)
    lm = model(w)
    return w, lm, flutter(lm, SWEEP)


def simulate(speed: float, mode: np.ndarray, n_steps: int = 300, amplitude: float = 0.05):
    """Free response at ``speed`` [m/s] from the initial velocity ``amplitude * mode / max|mode|``
    (a full-order vector, e.g. a column of ``LinearModel.structure.Phi``); returns t (k,) [s],
    the wingtip node position (k, 3) [m] and the force element."""
    from zfold_mbs.plugin.time_domain import register_force_element, solve_dynamic

    w = build()
    wk = wake()
    el = register_force_element(w.mbs, w.attachment, speed=speed, density=RHO, dt=wk.row_length / speed,
                                wake_rows=wk.n_rows)
    sensor = w.mbs.AddSensor(eii.SensorNode(nodeNumber=w.tip_node, storeInternal=True,
                                            outputVariableType=exu.OutputVariableType.Position))
    w.mbs.Assemble()
    w.mbs.systemData.SetODE2Coordinates_t(list(amplitude * mode / np.abs(mode).max()),
                                          configuration=exu.ConfigurationType.Initial)
    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps, ss.timeIntegration.endTime = n_steps, n_steps * el.dt
    ss.timeIntegration.adaptiveStep = False
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.newton.relativeTolerance = 1e-6
    ss.timeIntegration.newton.absoluteTolerance = 1e-5      # EA = 1e9: residual round-off ~1e-7
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = el.dt
    ss.show.computationTime, ss.show.statistics = False, False
    solve_dynamic(w.mbs, el, ss)
    d = w.mbs.GetSensorStoredData(sensor)
    return d[:, 0], d[:, 1:4], el


def main() -> None:  # pragma: no cover - printed figures
    w, lm, res = analyse()
    print("modes [Hz]:", np.round(lm.structure.frequencies_hz, 3))
    print(f"flutter speed {res.flutter_speed:.2f} m/s at {res.flutter_frequency:.2f} rad/s")
    for b in res.branches:
        print(f"  {b.ancestor:6s} {b.status:9s} V0={b.neutral_speed}  energy={ {k: round(v, 3) for k, v in b.energy.items()} }")
    flut = [b for b in res.branches if b.neutral_speed == res.flutter_speed][0]
    mode = lm.structure.Phi[:, lm.structure.labels.index(flut.ancestor)]
    for factor in (0.9, 1.1):
        t, x, _ = simulate(factor * res.flutter_speed, mode)
        ratio = np.abs(x[t > t[-1] - 0.3, 2]).max() / np.abs(x[(t > 0.3) & (t < 0.6), 2]).max()
        print(f"{factor:.1f} U_F: wingtip heave amplitude ratio (last 0.3 s / 0.3-0.6 s) {ratio:.3f}")


if __name__ == "__main__":
    main()
