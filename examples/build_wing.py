"""Build the wing from a card, get the Exudyn MainSystem, add a body and solve it with Exudyn's own tools.

The Goland wing (a single clamped beam) gets a 50 kg point mass hung on its
tip through a spherical joint; gravity acts on that mass only, and Exudyn's
static solver finds the deflected shape. The tip deflection is compared with
the Euler-Bernoulli cantilever value w = P L^3 / (3 EI).

Run:  python examples/build_wing.py      (add --render to open Exudyn's renderer)
"""
import sys

import exudyn as exu
import exudyn.itemInterface as eii

from zfold_mbs import api as zf


def main(render: bool = False) -> dict:
    card = zf.load_card("goland")                    # shipped card, by name
    wing = zf.build_wing(card)                       # zfold_mbs Structure; wing.mbs is the MainSystem
    mbs = wing.mbs
    tip = int(wing.nodes[-1])                        # Exudyn node of the tip station
    tip_position = wing.geometry.r0[-1]

    # add a body: a point mass at the tip, joined to the beam's tip node
    mass, g = 50.0, 9.81
    node = mbs.AddNode(eii.NodePoint(referenceCoordinates=list(tip_position)))
    body = mbs.AddObject(eii.MassPoint(mass=mass, nodeNumber=node))
    m_body = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    m_mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=body))
    m_tip = mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=tip))
    mbs.AddObject(eii.SphericalJoint(markerNumbers=[m_tip, m_body]))
    mbs.AddLoad(eii.LoadMassProportional(markerNumber=m_mass, loadVector=[0.0, 0.0, -g]))
    mbs.Assemble()

    # solve with Exudyn's own static solver
    ss = exu.SimulationSettings()
    ss.staticSolver.newton.relativeTolerance = 1e-8   # the near-rigid axial stiffness puts the residual's
    ss.staticSolver.newton.absoluteTolerance = 1e-6   # round-off far above Exudyn's default 1e-10
    ss.staticSolver.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    mbs.SolveStatic(ss)
    w = float(mbs.GetNodeOutput(tip, exu.OutputVariableType.Displacement)[2])

    L, EI = card.components[0].length, card.components[0].ei_out
    w_beam = -mass * g * L**3 / (3.0 * EI)
    print(f"{card.model.name}: tip deflection under a {mass:g} kg tip mass: {w * 1e3:.4f} mm "
          f"(Euler-Bernoulli {w_beam * 1e3:.4f} mm, {100 * (w / w_beam - 1):+.3f} %)")
    if render:
        exu.StartRenderer()
        mbs.WaitForUserToContinue()
        exu.StopRenderer()
    return {"tip_deflection_m": w, "euler_bernoulli_m": w_beam, "n_ode2": wing.n_ode2}


if __name__ == "__main__":
    main(render="--render" in sys.argv)
