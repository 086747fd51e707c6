"""Pitch-plunge typical section built directly in Exudyn, UVLM attached through the plugin API.

A rigid, flat, rectangular wing of aspect ratio AR (full span; the model is the
half wing with the mirror image) sits on a plunge spring and a pitch spring at
its elastic axis. Classical parameters (Bisplinghoff, Ashley & Halfman;
Hodges & Pierce, Sec. 5.5), per unit span:

    a = -1/5      elastic axis, semichords aft of mid-chord
    e = -1/10     centre of mass, semichords aft of mid-chord (x_theta = e - a = 1/10)
    mu = 20       m / (pi rho b^2)
    r^2 = 6/25    I_theta / (m b^2), about the elastic axis
    sigma = 2/5   omega_h / omega_theta

The Exudyn model is what a user would write: one ``ObjectRigidBody`` on a
``NodeRigidBodyRxyz`` at the elastic axis, four coordinate constraints to
ground (x, y, roll, yaw) and two coordinate springs (plunge z, pitch about y).
The surface is carried by two points of the body (root and tip of the
elastic axis), so it moves rigidly with it. Structural coordinates: the
node's z and pitch coordinates (``coordinates=[(node, 2), (node, 4)]``).

Run ``python examples/plugin_typical_section.py`` for the flutter speed at
AR 10, 20, 40 and a short time-domain check around it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import exudyn as exu
import exudyn.itemInterface as eii
from exudyn.utilities import RigidBodyInertia

from aero.linear import WakeSettings
from zfold_mbs.plugin import LiftingSurface, SurfaceAttachment, attach_surfaces, body, linear_model

# classical typical section
A, E, MU, R2, SIGMA = -0.2, -0.1, 20.0, 6.0 / 25.0, 0.4
CHORD, RHO, OMEGA_THETA = 1.0, 1.225, 40.0     # m, kg/m^3, rad/s
B = CHORD / 2.0


@dataclass(frozen=True)
class TypicalSection:
    """The Exudyn model and its attachment.

    mbs : MainSystem; node, body : the wing's node and ObjectRigidBody
    plunge_coordinate, pitch_coordinate : (node, local ODE2 index) of z and pitch
    attachment : zfold_mbs.plugin.Attachment
    half_span : float [m]
    """

    system: object
    mbs: object
    node: int
    body: int
    attachment: object
    half_span: float

    @property
    def coordinates(self):
        return [(self.node, 2), (self.node, 4)]


def section_properties() -> dict:
    """Per-unit-span mass [kg/m], static moment [kg], inertia about the axis [kg m], springs."""
    m = MU * math.pi * RHO * B**2
    x_theta = E - A
    i_theta = m * R2 * B**2
    return {"m": m, "x_theta": x_theta, "I_theta": i_theta,
            "k_h": m * (SIGMA * OMEGA_THETA) ** 2, "k_theta": i_theta * OMEGA_THETA**2}


def build(aspect_ratio: float, chord_panels: int = 8, span_panels: int = 12,
          span_spacing: str = "tip") -> TypicalSection:
    """The Exudyn typical section of full-span aspect ratio ``aspect_ratio`` with its surface attached."""
    p = section_properties()
    half = 0.5 * aspect_ratio * CHORD
    x_ea = (1.0 + A) * B                      # elastic axis aft of the leading edge
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    m = p["m"] * half
    i_cg = (p["I_theta"] - p["m"] * (p["x_theta"] * B) ** 2) * half
    i_roll = m * half**2 / 12.0
    inertia = RigidBodyInertia(mass=m, inertiaTensor=np.diag([i_roll, i_cg, i_roll + i_cg]),
                               com=[p["x_theta"] * B, 0.0, 0.0], inertiaTensorAtCOM=True)
    wing = mbs.CreateRigidBody(inertia=inertia, referencePosition=[x_ea, 0.5 * half, 0.0],
                               nodeType=exu.NodeType.RotationRxyz, returnDict=True)
    n, b = wing["nodeNumber"], wing["bodyNumber"]
    ground = mbs.AddNode(eii.NodePointGround())
    mg = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    springs = {2: p["k_h"] * half, 4: p["k_theta"] * half}
    for j in range(6):
        mj = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n, coordinate=j))
        if j in springs:
            mbs.AddObject(eii.CoordinateSpringDamper(markerNumbers=[mg, mj], stiffness=springs[j], damping=0.0))
        else:
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[mg, mj]))
    surface = LiftingSurface(root_leading_edge=(0.0, 0.0, 0.0), span=(0.0, half, 0.0), chord=CHORD,
                             chord_panels=chord_panels, span_panels=span_panels, span_spacing=span_spacing,
                             name="wing")
    att = attach_surfaces(mbs, SurfaceAttachment(surface, carriers=(body(b, (0.0, -0.5 * half, 0.0)),
                                                                     body(b, (0.0, 0.5 * half, 0.0)))),
                          mirror=True)
    return TypicalSection(system=system, mbs=mbs, node=n, body=b, attachment=att, half_span=half)


def wake(chord_panels: int = 8, wake_chords: float = 20.0, rows_per_panel: float = 1.0) -> WakeSettings:
    """Flat wake of rows one chordwise panel long (``rows_per_panel`` = 1), ``wake_chords`` long."""
    dx = CHORD / chord_panels / rows_per_panel
    return WakeSettings(int(round(wake_chords * CHORD / dx)), dx)


def model(ts: TypicalSection, chord_panels: int = 8, wake_chords: float = 20.0):
    """The coupled linear model in q = (z, theta) (plunge up [m], pitch nose-up [rad])."""
    return linear_model(ts.mbs, ts.attachment, density=RHO, wake=wake(chord_panels, wake_chords),
                        coordinates=ts.coordinates, labels=("plunge", "pitch"))


SPANWISE_PANELS = {10: 10, 20: 14, 40: 20}   # tip-clustered panels per half span


def flutter_trend(aspect_ratios=(10, 20, 40), speeds=np.linspace(30.0, 55.0, 6)) -> dict:
    """{AR: PluginFlutter} for the typical section at each full-span aspect ratio."""
    from zfold_mbs.plugin.flutter import flutter

    return {ar: flutter(model(build(ar, span_panels=SPANWISE_PANELS.get(ar, 20))), speeds) for ar in aspect_ratios}


def free_response(aspect_ratio: float, speed: float, n_steps: int, pitch_rate: float = 0.05):
    """Time-domain free response with the UVLM force element in the user's own SolveDynamic.

    Starts from rest in the pitch-rate ``pitch_rate`` [rad/s]; returns t (k,) [s],
    (z [m], theta [rad]) (k, 2) and the force element."""
    from zfold_mbs.plugin.time_domain import register_force_element, solve_dynamic

    ts = build(aspect_ratio, span_panels=SPANWISE_PANELS.get(aspect_ratio, 20))
    w = wake()
    el = register_force_element(ts.mbs, ts.attachment, speed=speed, density=RHO, dt=w.row_length / speed,
                                wake_rows=w.n_rows)
    sensor = ts.mbs.AddSensor(eii.SensorNode(nodeNumber=ts.node, storeInternal=True,
                                             outputVariableType=exu.OutputVariableType.Coordinates))
    ts.mbs.Assemble()
    v0 = np.zeros(6)
    v0[4] = pitch_rate
    ts.mbs.systemData.SetODE2Coordinates_t(list(v0), configuration=exu.ConfigurationType.Initial)
    ss = exu.SimulationSettings()            # the user's own settings
    ss.timeIntegration.numberOfSteps = n_steps
    ss.timeIntegration.endTime = n_steps * el.dt
    ss.timeIntegration.adaptiveStep = False  # required by the force element
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = el.dt
    ss.show.computationTime = False
    ss.show.statistics = False
    solve_dynamic(ts.mbs, el, ss)
    d = ts.mbs.GetSensorStoredData(sensor)
    return d[:, 0], d[:, [3, 5]], el


def main() -> None:  # pragma: no cover - printed figures
    trend = flutter_trend()
    for ar, res in trend.items():
        print(f"AR {ar:3d}: U_F = {res.flutter_speed:.3f} m/s, U_F / (b omega_theta) = "
              f"{res.flutter_speed / (B * OMEGA_THETA):.4f}, omega_F / omega_theta = "
              f"{res.flutter_frequency / OMEGA_THETA:.4f}")
    U_F = trend[10].flutter_speed
    for factor in (0.95, 1.05):
        t, y, _ = free_response(10, factor * U_F, 450)
        late = np.abs(y[t > t[-1] - 0.25, 1]).max() / np.abs(y[(t > 0.25) & (t < 0.5), 1]).max()
        print(f"AR 10 at {factor:.2f} U_F: pitch amplitude ratio (last 0.25 s / 0.25-0.5 s) {late:.3f}")


if __name__ == "__main__":
    main()
