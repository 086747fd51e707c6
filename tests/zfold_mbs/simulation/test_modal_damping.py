"""Modal structural damping of the time domain (``RunSettings.modal_damping``, run.ModalDamping).

References: (1) still air: the full-order linear system (M, C, K) with
C = B diag(2 zeta omega) B^T, B = M Phi X (the analyses' C_s = Phi^T C Phi on the
basis), on the constraint nullspace, and the generalized-alpha amplification
matrix for the scheme's own frequency and numerical dissipation; (2) in air below
flutter: the damped and undamped descriptor pencils (Eq. 21) of the same card.
"""
import dataclasses

import numpy as np

from zfold_mbs.card import load_card
from zfold_mbs.coupling.primitives import coupled_model
from zfold_mbs.simulation.crosscheck import crosscheck_card, free_response, pencil_eigenvalues, separable_root
from zfold_mbs.simulation.manoeuvre import InitialState
from zfold_mbs.simulation.response_fit import matrix_pencil
from zfold_mbs.simulation.run import ModalDamping, RunSettings, Simulation, generalized_alpha_amplification
from zfold_mbs.structure.basis import structural_model

CARD = "models/zfold_baseline.toml"


def _full_order_damped_eigenvalue(model, md: ModalDamping, near: complex) -> complex:
    """Eigenvalue nearest ``near`` of the full-order (M, C, K) with the modal damping's C."""
    fo, lie = model.full, model.structure
    j = (lie.ode2_index[:, None] + np.arange(6)[None, :]).ravel()
    B = np.zeros((fo.M.shape[0], md.n_modes))
    B[j] = md.B.reshape(-1, md.n_modes)
    C = B @ np.diag(md.rates) @ B.T
    N = fo.N
    M, K, D = N.T @ fo.M @ N, N.T @ fo.K @ N, N.T @ C @ N
    m = len(M)
    A = np.block([[np.zeros((m, m)), np.eye(m)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    ev = np.linalg.eigvals(A)
    return complex(ev[np.argmin(np.abs(ev - near))])


def _still_air_run(card, model, xdot, dt, duration, on):
    sim = Simulation(card, RunSettings(speed=0.0, duration=duration, dt=dt, modal_damping=on,
                                       initial=InitialState("mode", q=np.zeros(model.n_q), xdot=xdot)), model=model)
    res = sim.run()
    h = res.histories
    y = np.column_stack([h[c] / np.std(h[c]) for c in h if c.endswith("_dz_m") or c.endswith("_twist_deg")])
    return res, matrix_pencil(h["t"][:-1], y[:-1], order=4)


def test_still_air_decay_is_zeta_omega_of_the_mode():
    # First bending B1 of the card's family basis (0.0827 Hz; the full-order mode is within
    # 0.01 %, so the reduced mode is a full-order eigenvector to that accuracy). Velocity start
    # along Phi X_1 (1 mm peak), 32 steps per period (omega dt = 0.196), 6 periods (192 steps).
    card = load_card(CARD)
    model = structural_model(card)
    zeta = card.damping.modal_ratio
    assert zeta == 0.005
    f = float(model.frequencies_hz[0])
    omega = 2 * np.pi * f
    dt = 1.0 / (32 * f)
    x = model.Phi @ model.modes[:, 0]
    j = model.structure.ode2_index[:, None] + np.arange(3)[None, :]
    xdot = 1e-3 / np.abs(x[j]).max() * omega * x
    md = ModalDamping(model, zeta, dt)
    assert md.n_modes == 1  # omega dt <= 1: B1 alone at this step
    # the full-order damped eigenvalue is -zeta omega of the reduced mode (measured to 2e-7)
    ref = _full_order_damped_eigenvalue(model, md, 1j * omega)
    assert abs(-ref.real / (zeta * omega) - 1.0) < 1e-3
    lam = np.linalg.eigvals(generalized_alpha_amplification(ref.imag * dt, 0.8))
    principal = lam[np.argmax(np.abs(lam.imag))]
    sigma_num, omega_num = np.log(abs(principal)) / dt, np.angle(principal) / dt   # -2.7e-6 1/s
    res_on, fit_on = _still_air_run(card, model, xdot, dt, 6.0 / f, True)
    res_off, fit_off = _still_air_run(card, model, xdot, dt, 6.0 / f, False)
    s_on, s_off = fit_on.nearest(ref), fit_off.nearest(ref)
    # off: the decay is the scheme's numerical dissipation, 0.1 % of zeta omega (fitted
    # -2.9e-6 against ln|lambda| / dt = -2.7e-6 1/s): within 0.1 % of zeta omega of it
    assert abs(sigma_num) < 2e-3 * zeta * omega
    assert abs(s_off.real - sigma_num) < 1e-3 * zeta * omega
    # on: the decay beyond the numerical one equals zeta omega within 3 %. Measured +0.87 % at
    # 32 steps per period and +0.22 % at 64: the O((omega dt)^2) error of the explicit damping
    # force (evaluated at the predicted end-of-step velocity, constant over the step)
    assert abs((s_on.real - s_off.real) / ref.real - 1.0) < 0.03
    # frequency: the scheme's own arg(lambda) / dt within 0.1 % (measured 1e-5)
    assert abs(s_on.imag / omega_num - 1.0) < 1e-3
    assert abs(s_off.imag / omega_num - 1.0) < 1e-3
    rec = res_on.summary["structural_damping"]
    assert rec["model"] == "modal" and rec["modal_ratio"] == 0.005 and rec["modes"] == 1
    assert rec["basis"] == "family" and rec["of_modes"] == model.n_q
    assert res_off.summary["structural_damping"]["model"] == "none"


def test_zero_modal_ratio_gives_the_undamped_histories_bit_for_bit():
    card = load_card(CARD)
    card0 = dataclasses.replace(card, damping=dataclasses.replace(card.damping, modal_ratio=0.0))
    model = structural_model(card)
    qdot = np.zeros(model.n_q)
    qdot[model.index("B3")] = 0.01
    out = []
    for c, on in ((card0, True), (card, False)):
        sim = Simulation(c, RunSettings(speed=0.0, dt=0.01, duration=0.3, modal_damping=on,
                                        initial=InitialState("mode", q=np.zeros(model.n_q), qdot=qdot)), model=model)
        out.append(sim.run())
    for key in out[0].histories:
        assert np.array_equal(out[0].histories[key], out[1].histories[key]), key
    assert out[0].summary["structural_damping"]["model"] == "none"
    assert out[0].summary["structural_damping"]["reason"] == "card modal_ratio 0"
    # and the damping does act in the default run of the same start
    sim = Simulation(card, RunSettings(speed=0.0, dt=0.01, duration=0.3,
                                       initial=InitialState("mode", q=np.zeros(model.n_q), qdot=qdot)), model=model)
    h = sim.run().histories
    assert not np.array_equal(h["tip3_dz_m"], out[1].histories["tip3_dz_m"])


def test_damped_free_response_in_air_matches_the_damped_descriptor_eigenvalue():
    # 5 m/s (below V_f = 5.79 m/s), the cross-check card (3 vectors per family, full-order
    # wake) and root of test_simulation_crosscheck's short test (the least-damped
    # aerodynamically damped root below 15 rad/s, -0.710+3.213i undamped). The same start is
    # run with the modal damping off and on. Descriptor: the card's C_s shifts the root by
    # -0.01694-0.00354i 1/s; simulation: -0.01688-0.00357i (|difference| 0.4 % of the shift;
    # 14 of the 29 reduced modes carry it at omega dt <= 1). Asserted: the shift within 5 %
    # of its size (the fit of the two 4.5 s records; their common error cancels), and the
    # damped root within 2 % in growth and 0.5 % in frequency of the damped descriptor
    # eigenvalue (measured +0.21 %, -0.05 %).
    card = crosscheck_card(load_card(CARD), fold_deg=0.0)
    model = coupled_model(card, reduce=False)
    U = 5.0
    lam, V = pencil_eigenvalues(model.full, U, damped=False)
    lam_d, _ = pencil_eigenvalues(model.full, U, damped=True)
    j = separable_root(lam)
    ref = complex(lam[j])
    ref_d = complex(lam_d[np.argmin(np.abs(lam_d - ref))])
    shift = ref_d - ref
    assert -shift.real > 0.01  # the card's damping moves this root visibly (0.017 1/s)
    res_off, fit_off, _ = free_response(card, model, U, ref, V[:, j], duration=4.5, skip=0.5, modal_damping=False)
    res_on, fit_on, _ = free_response(card, model, U, ref, V[:, j], duration=4.5, skip=0.5, modal_damping=True)
    s_off, s_on = fit_off.nearest(ref), fit_on.nearest(ref_d)
    assert abs((s_on - s_off) - shift) < 0.05 * abs(shift), (s_on - s_off, shift)
    assert abs(s_on.real / ref_d.real - 1.0) < 0.02
    assert abs(s_on.imag / ref_d.imag - 1.0) < 0.005
    assert res_on.summary["structural_damping"]["model"] == "modal"
