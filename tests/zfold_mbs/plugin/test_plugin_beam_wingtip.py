"""Second user model: a user-built Exudyn beam with a rigid wingtip on a hinge (examples/plugin_beam_wingtip.py).

References, each independent of what it checks:

* attachment linearization (N_q1, N_v's station Jacobian, P_out) against finite
  differences of the nonlinear map through Exudyn's own node outputs;
* the load pullback against Exudyn's own generalized forces: the right-hand side
  of the user's system (``ComputeODE2RHS``) with the plugin's loads applied,
  projected on the basis, equals P_out f of the linear model;
* the Lie-group version of the same model (other coordinates, other linearization
  path) gives the same flutter speed;
* the time-domain free response (user's SolveDynamic + plugin pre-step loads)
  decays below and grows above the flutter speed at the descriptor's rate.
"""
import importlib.util
import pathlib
import sys

import numpy as np
import pytest

import exudyn as exu

from zfold_mbs.plugin import node_states, station_states
from zfold_mbs.plugin.flutter import flutter
from zfold_mbs.plugin.time_domain import PluginForceElement
from zfold_mbs.simulation.response_fit import matrix_pencil

_PATH = pathlib.Path(__file__).resolve().parents[3] / "examples" / "plugin_beam_wingtip.py"
_spec = importlib.util.spec_from_file_location("plugin_beam_wingtip", _PATH)
ex = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = ex          # the example's dataclasses need their module registered
_spec.loader.exec_module(ex)

@pytest.fixture(scope="module")
def wing():
    return ex.analyse()


def test_flutter_of_the_user_model_is_found_and_lie_group_coordinates_agree(wing):
    _, lm, res = wing
    assert res.flutter_speed is not None and 20.0 < res.flutter_speed < 50.0
    _, _, res2 = ex.analyse(lie_group=True)
    # same physics, other coordinates and linearization path: round-off agreement
    assert res2.flutter_speed == pytest.approx(res.flutter_speed, rel=1e-8)
    assert res2.flutter_frequency == pytest.approx(res.flutter_frequency, rel=1e-8)
    np.testing.assert_allclose(res2.model.structure.frequencies_hz, lm.structure.frequencies_hz, rtol=1e-8)
    # the in-plane mode of the flat surface sees no normal wash: inert, never a crossing
    assert "inert" in [b.status for b in res.branches]


def test_attachment_linearization_matches_the_nonlinear_map(wing):
    """Station displacement and normal rotation from Exudyn states x = eps Phi q against
    J q and N_q1 q (first-order error, relative ~ eps)."""
    w, lm, _ = wing
    mbs, att, us = w.mbs, w.attachment, lm.structure
    rng = np.random.default_rng(3)
    q = rng.standard_normal(us.n_q)
    c0 = np.asarray(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Initial))
    lat0 = lm.attached.lattice
    errs = []
    for eps in (1e-3, 5e-4):
        mbs.systemData.SetODE2Coordinates(list(c0 + eps * us.Phi @ q), configuration=exu.ConfigurationType.Current)
        lat = att.lattice_at(*station_states(att, node_states(mbs, att))[:2])
        dX = (lat.collocation - lat0.collocation) / eps
        dn = (lat.normals[:, 0] - lat0.normals[:, 0]) / eps
        e1 = np.abs(dX - lm.attached.J_collocation @ q).max() / np.abs(dX).max()
        e2 = np.abs(dn - lm.attached.N_q1 @ q).max() / np.abs(dn).max()
        errs.append((e1, e2))
    mbs.systemData.SetODE2Coordinates(list(c0), configuration=exu.ConfigurationType.Current)
    (a1, a2), (b1, b2) = errs
    assert max(a1, a2) < 5e-3             # measured 8e-4 (J) and 7e-6 (N_q1) at eps = 1e-3
    # first order: halving eps halves the error
    assert b1 / a1 == pytest.approx(0.5, abs=0.1) and b2 / a2 == pytest.approx(0.5, abs=0.1)


def test_pullback_equals_exudyn_generalized_force(wing):
    """Plugin loads (one UVLM step at the reference, 3 deg incidence) written into the user's
    system: Phi^T (Exudyn's ODE2 right-hand side) = P_out f, f the panel normal forces."""
    w0, lm, _ = wing
    w = ex.build()
    el = PluginForceElement(w.mbs, w.attachment, freestream=40.0 * np.array([np.cos(0.05), 0.0, np.sin(0.05)]),
                            density=ex.RHO, dt=0.01, wake_rows=20)
    w.mbs.Assemble()
    F, M, loads = el.loads_at(node_states(w.mbs, w.attachment, exu.ConfigurationType.Initial))
    el.set_loads(F, M)
    f = np.einsum("pk,pk->p", loads.panel_forces, lm.attached.lattice.normals)
    ss = exu.SimulationSettings()
    ss.show.computationTime, ss.show.statistics, ss.staticSolver.verboseMode = False, False, 0
    solver = exu.MainSolverStatic()
    solver.InitializeSolver(w.mbs, ss)
    solver.ComputeODE2RHS(w.mbs)
    r = np.array(solver.GetSystemResidual())[: solver.GetODE2size()]
    solver.FinalizeSolver(w.mbs, ss)
    Q = lm.structure.Phi.T @ r
    P_f = lm.attached.P_out @ f
    assert np.abs(P_f).max() > 1.0                  # a real load, not zero against zero
    np.testing.assert_allclose(Q, P_f, rtol=0, atol=1e-8 * np.abs(P_f).max())


FACTORS = (0.9, 1.1)


@pytest.fixture(scope="module")
def responses(wing):
    """Free responses from a velocity along the flutter-branch ancestor mode at FACTORS x U_F:
    {factor: (matrix-pencil exponent of the wingtip heave after 0.3 s, descriptor eigenvalue of
    the flutter branch, element)}."""
    _, lm, res = wing
    j = [b.branch for b in res.branches if b.status == "crossing" and b.neutral_speed == res.flutter_speed][0]
    mode = lm.structure.Phi[:, lm.structure.labels.index(res.branches[j].ancestor)]
    out = {}
    for factor in FACTORS:
        U = factor * res.flutter_speed
        lam = complex(flutter(lm, [0.9 * U, U]).result.tracked.eigenvalues[j, -1])
        t, x, el = ex.simulate(U, mode, n_steps=300)
        keep = t > 0.3
        out[factor] = (matrix_pencil(t[keep], x[keep, 2, None], 8).nearest(lam), lam, el)
    return out


@pytest.mark.parametrize("factor", FACTORS)
def test_time_domain_grows_above_and_decays_below(factor, responses):
    """Growth rate and frequency against the descriptor (measured 6 % and 3 % on Re lam:
    staggered coupling, lagged Kutta; frequency 0.4 %)."""
    s, lam, el = responses[factor]
    assert np.sign(s.real) == np.sign(factor - 1.0)
    assert s.real == pytest.approx(lam.real, rel=0.12)
    assert s.imag == pytest.approx(lam.imag, rel=0.01)
    h = el.histories()
    assert h["t"].size == 300 and np.all(np.isfinite(h["force"]))


def test_time_domain_neutral_speed_matches_the_descriptor(responses):
    """Re s interpolated between 0.9 and 1.1 U_F against the same interpolation of the descriptor's
    Re lam (curvature error cancels): within 1 % (measured 0.45 %; a 0.1 1/s bias of Re s is
    about 0.6 % in speed at dRe/dU = 0.48 1/m)."""
    (sa, la, _), (sb, lb, _) = responses[FACTORS[0]], responses[FACTORS[1]]
    fa, fb = FACTORS

    def zero(ga, gb):
        return fa + (fb - fa) * (-ga) / (gb - ga)

    assert zero(sa.real, sb.real) == pytest.approx(zero(la.real, lb.real), rel=1e-2)


def _still_air_eigenvalues(us):
    """Eigenvalues of M_s s^2 + C_s s + K_s (first-order companion form, dense)."""
    n = us.n_q
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(us.M_s, us.K_s), -np.linalg.solve(us.M_s, us.C_s)]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    return lam[np.argsort(lam.imag)]


def test_modal_damping_gives_the_modal_ratio_on_the_still_air_structure(wing):
    from zfold_mbs.plugin import linearize_structure, modal_damping

    w, lm, _ = wing
    us0 = lm.structure
    assert np.abs(us0.C_s).max() < 1e-12 * np.abs(us0.K_s).max()     # the example has no Exudyn damping
    zeta = np.array([0.01, 0.02, 0.03, 0.05, 0.1, 0.2])
    us = linearize_structure(w.mbs, w.attachment, modes=ex.MODES, modal_damping=zeta)
    np.testing.assert_allclose(us.C_s, modal_damping(lm, zeta), rtol=0, atol=1e-10 * np.abs(us.C_s).max())
    omega = 2 * np.pi * us0.frequencies_hz
    expected = -zeta * omega + 1j * omega * np.sqrt(1 - zeta**2)
    lam = _still_air_eigenvalues(us)
    np.testing.assert_allclose(lam, expected, rtol=1e-10)
    # the modal basis is mass-normalized: C_s is diag(2 zeta omega) up to the round-off
    # non-diagonality of Exudyn's K_s in its own modes
    np.testing.assert_allclose(us.C_s, np.diag(2 * zeta * omega), rtol=0, atol=1e-7 * np.abs(us.C_s).max())


def test_docs_damping_snippets_run_on_the_beam_wingtip():
    """docs/plugin.md's modal-damping and linearize_structure snippets (its second and third
    code blocks) on this example's MainSystem: the still-air damping ratios are the ones asked for."""
    import re

    from zfold_mbs.plugin import linear_model

    blocks = re.findall(r"```python\n(.*?)```", (_PATH.parents[1] / "docs" / "plugin.md").read_text(), re.S)
    w = ex.build()
    ratios = {1: np.full(8, 0.02), 2: np.array([0.01] * 4 + [0.03] * 4)}
    for k, zeta in ratios.items():
        ns = {"mbs": w.mbs, "att": w.attachment, "wake": ex.wake(), "linear_model": linear_model}
        exec(compile(blocks[k], "docs/plugin.md", "exec"), ns)
        lam = _still_air_eigenvalues(ns["model"].structure)
        np.testing.assert_allclose(-lam.real / np.abs(lam), zeta, rtol=1e-9)
