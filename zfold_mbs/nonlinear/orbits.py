"""Periodic orbits of the wing's 1:2 normal form, their Floquet multipliers and the 26-state check
(paper Sec. VI B, Eq. 50-52, Table 7, Figs. 20-21).

Point (the Eq. 51 analogue, a declared choice)
----------------------------------------------
The paper shoots at (-0.2412, 12.61 deg, 4.971 m/s), just past its resonant point. Its
orbits imply (``analyses.normal_form.periodic.unfolding_for_amplitudes`` on its Table 5
and 7) the unfolding beta_L_hat = 1.7e-6, beta_H_hat = 3.6e-6, |delta_hat| = 5.4e-4. In
our model Re(a_HH) > 0 (docs/nonlinear.md): the high-frequency cycle exists only where
the H pair is damped, beta_H < 0, and is then unstable. The point used here is the one of
the direct descriptor where

    beta_L_hat = TARGET_BETA_L,   delta_hat = TARGET_DELTA,
    beta_H_hat = -Re(a_HH(P0)) TARGET_R_H^2

(the paper's beta_L and |delta|, and beta_H such that the high-frequency cycle has the
paper's normalized amplitude), found by Newton from P0 on the conditions of Eq. (38)
shifted by these targets. The sign of delta is the one (omega_H > 2 omega_L) at which a
phase-locked state with r_L > r_H (the paper's type) exists in our normal form. The normal
form is then recomputed at that point (its own linear part, coefficients and rho_work).

Orbits: the high-frequency-dominant cycle from the closed form of
``analyses.normal_form.periodic.hopf_cycle``, the mixed one from the phase-locked state with
the largest r_L / r_H, each corrected by Newton shooting (Eq. 50) with Floquet multipliers
from the variational equations (Eq. 52).

26-state check: x(0) = K^[3](rho_work z0) (Eq. 48), the 26-state model integrated for
``N_PERIODS`` periods of the orbit; reported: the relative state closure after one period
||x(T) - x(0)|| / ||x(0)||, and the drift of the B3 tip twist's first harmonic (at the orbit
frequency) between the first and the last period: amplitude ratio - 1 and phase change [rad].
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from analyses.continuation import newton_scaled
from analyses.normal_form.periodic import (DoubleHopfField, HopfCycle, NormalFormOrbit, PhaseLockedState,
                                           hopf_cycle, orbit_from_guess, phase_locked_states)
from zfold_mbs.card import Card
from zfold_mbs.errors import InputError, SolverError
from zfold_mbs.nonlinear.model import WingPoint, nonlinear_model, wing_point_model
from zfold_mbs.nonlinear.hinge_sweep import hinge_channels
from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES, WingNormalForm, wing_normal_form

__all__ = ["N_PERIODS", "PAPER_TABLE7", "TARGET_BETA_L", "TARGET_DELTA", "TARGET_R_H", "WingOrbit", "WingOrbits",
           "check_26_state", "eq51_point", "normal_form_field", "paper_table7_from_table5", "wing_orbits",
           "wing_orbits_study"]

TARGET_BETA_L = 1.7e-6
TARGET_DELTA = 5.4e-4
TARGET_R_H = 0.233193
N_PERIODS = 50
#: the paper's Table 7 and Sec. VI B (docs/references.md Sec. 6.2)
PAPER_TABLE7 = {
    "high_dominant": {"period_s": 0.758762601, "shooting_residual": 7.303e-9, "closure": 5.568e-8,
                      "largest_nontrivial_modulus": 0.999970, "peak_amplitudes": [2.07e-6, 0.233193]},
    "mixed": {"period_s": 1.51469681, "shooting_residual": 9.989e-9, "closure": 1.852e-7,
              "largest_nontrivial_modulus": 0.999852, "peak_amplitudes": [0.126278, 0.002904],
              "psi_interval_rad": 0.019},
    "period_ratio": 1.99627,
    "point": {"offset": -0.2412, "fold_deg": 12.61, "speed_m_s": 4.971},
}


def _pair(z) -> list:
    return [float(np.real(z)), float(np.imag(z))]


def normal_form_field(wnf: WingNormalForm) -> DoubleHopfField:
    """Eq. (44) of a wing normal form as a :class:`DoubleHopfField` (scaled, tau = omega0 t)."""
    lL, lH = wnf.normal_form.scaled_eigenvalues
    return DoubleHopfField(lL, lH, {k: wnf.coefficients[k] for k in COEFFICIENT_NAMES})


@dataclass(frozen=True, eq=False)
class WingOrbit:
    """One orbit: kind ("high_dominant" | "mixed"), the shot orbit, its closed-form reference
    (HopfCycle or PhaseLockedState) and the 26-state check (dict, or None when skipped)."""

    kind: str
    orbit: NormalFormOrbit
    reference: HopfCycle | PhaseLockedState
    check26: dict | None

    def to_dict(self, omega0: float) -> dict:
        o = self.orbit
        return {"kind": self.kind, "period_s": o.period / omega0, "period_tau": o.period,
                "z0": [_pair(z) for z in o.z0], "shooting_residual": o.residual, "closure": o.closure,
                "newton_iterations": o.iterations,
                "floquet_multipliers": [_pair(m) for m in o.multipliers],
                "trivial_multiplier_distance": o.trivial_distance,
                "largest_nontrivial_modulus": o.largest_nontrivial_modulus,
                "peak_amplitudes": list(o.peak_amplitudes),
                "psi_interval_rad": None if math.isnan(o.psi_interval) else o.psi_interval,
                "closed_form": {"period_tau": self.reference.period,
                                "multipliers": [_pair(m) for m in self.reference.multipliers]},
                "closure_26_state": None if self.check26 is None else self.check26["closure"],
                "check_26_state": self.check26}


def wing_orbits(wnf: WingNormalForm) -> tuple[WingOrbit, WingOrbit]:
    """The high-frequency-dominant and the mixed orbit of the normal form (no 26-state check).

    Raises InputError when a family does not exist at the point.
    """
    from analyses.errors import AnalysisInputError

    f = normal_form_field(wnf)
    try:
        hc = hopf_cycle(f)
    except AnalysisInputError as exc:
        raise InputError(f"point: {exc}") from None
    states = [s for s in phase_locked_states(f, r_max=4.0) if s.r_H > 0]
    if not states:
        raise InputError("point: no phase-locked (mixed) state of Eq. (46) with amplitudes in (1e-4, 4)")
    state = max(states, key=lambda s: s.r_L / s.r_H)
    high = orbit_from_guess(f, hc.z0, hc.period)
    mixed = orbit_from_guess(f, state.z0, state.period)
    return WingOrbit("high_dominant", high, hc, None), WingOrbit("mixed", mixed, state, None)


def _harmonic(t, y, omega):
    """Complex first-harmonic amplitude of y(t) over the sampled window (trapezoid)."""
    return 2.0 * np.trapezoid(y * np.exp(-1j * omega * t), t) / (t[-1] - t[0])


def check_26_state(wnf: WingNormalForm, orbit: NormalFormOrbit, n_periods: int = N_PERIODS,
                   samples_per_period: int = 64, rtol: float = 1e-11) -> dict:
    """Start the 26-state model on the reconstructed orbit and integrate n_periods (module docstring).

    Returns {"closure", "n_periods", "amplitude_drift", "phase_drift_rad", "tip_twist_amplitude_deg"}.
    """
    model, nf = wnf.model, wnf.normal_form
    w0 = model.omega0
    T = orbit.period / w0
    zL, zH = orbit.z0
    x0 = np.real(nf.reconstruct(np.array([zL, np.conj(zL), zH, np.conj(zH)])))
    f, jac = model.vector_field()
    n = int(samples_per_period)
    t = np.linspace(0.0, n_periods * T, n_periods * n + 1)
    scale = max(np.abs(x0).max(), 1e-300)
    sol = solve_ivp(f, (0.0, t[-1]), x0, method="DOP853", t_eval=t, rtol=rtol, atol=rtol * scale)
    if not sol.success:
        raise SolverError(f"26-state integration failed: {sol.message}")
    x = sol.y
    closure = float(np.linalg.norm(x[:, n] - x0) / np.linalg.norm(x0))
    y = model.C[0] @ x
    omega = 2 * math.pi / T
    first = _harmonic(t[: n + 1], y[: n + 1], omega)
    last = _harmonic(t[-n - 1:], y[-n - 1:], omega)
    # the last window starts (n_periods - 1) T later: e^{-i omega t} is periodic, so phases compare
    return {"closure": closure, "n_periods": int(n_periods), "amplitude_drift": float(abs(last) / abs(first) - 1),
            "phase_drift_rad": float(np.angle(last / first)),
            "tip_twist_amplitude_deg": float(np.degrees(abs(first)))}


@dataclass(frozen=True, eq=False)
class WingOrbits:
    """Everything ``zfold orbits`` reports (``to_dict`` is orbits.json)."""

    point_info: dict
    wnf: WingNormalForm
    high: WingOrbit
    mixed: WingOrbit
    hinge_sweep: object
    timings: dict = field(default_factory=dict)

    @property
    def period_ratio(self) -> float:
        return self.mixed.orbit.period / self.high.orbit.period

    def to_dict(self) -> dict:
        w0 = self.wnf.model.omega0
        lL, lH = self.wnf.normal_form.scaled_eigenvalues
        return {"point": self.point_info, "omega0_rad_s": w0, "beta": self.wnf.model.restoring.beta,
                "rho_work": self.wnf.rho_work, "lambda_hat": {"L": _pair(lL), "H": _pair(lH)},
                "detuning_hat": self.wnf.normal_form.detuning,
                "coefficients": {k: _pair(self.wnf.coefficients[k]) for k in COEFFICIENT_NAMES},
                "time": "tau = omega0 t",
                "orbits": [self.high.to_dict(w0), self.mixed.to_dict(w0)],
                "period_ratio": self.period_ratio, "hinge_sweep": self.hinge_sweep.rows,
                "hinge_channels": hinge_channels(self.wnf),
                "paper_table7": PAPER_TABLE7, "paper_table7_from_table5": paper_table7_from_table5(),
                "timings_s": dict(self.timings)}


def paper_table7_from_table5() -> dict:
    """The paper's Floquet moduli recomputed from its Table 5 at the unfolding its orbits imply.

    beta_H, omega_H from the high orbit (amplitude, period); beta_L, delta from Eq. (46a-c) at the
    mixed orbit's amplitudes and omega_L from its period (the psi branch whose omega_H - 2 omega_L
    agrees with delta); then both orbits shot (docs/orbits.md). Returns the inputs' consistency
    (relative delta mismatch) and the recomputed largest nontrivial moduli and period ratio.
    """
    from analyses.normal_form.periodic import unfolding_for_amplitudes
    from zfold_mbs.nonlinear.normal_form import PAPER_TABLE5

    w0 = 28.2743339  # the paper's omega0 (Eq. 42)
    ph, pm = PAPER_TABLE7["high_dominant"], PAPER_TABLE7["mixed"]
    r_high, (rL, rH) = ph["peak_amplitudes"][1], pm["peak_amplitudes"]
    T_high, T_mixed = ph["period_s"] * w0, pm["period_s"] * w0
    omega_H = 2 * math.pi / T_high - PAPER_TABLE5["a_HH"].imag * r_high**2
    best = None
    for bL, bH, delta, psi in unfolding_for_amplitudes(PAPER_TABLE5, r_high, rL, rH):
        probe = DoubleHopfField(bL, bH + 1j * delta, PAPER_TABLE5)
        omega_L = 2 * math.pi / T_mixed - probe.theta_L_rate(rL, rH, psi)
        mismatch = abs(omega_H - 2 * omega_L - delta) / abs(delta)
        if best is None or mismatch < best[0]:
            best = (mismatch, bL, bH, delta, omega_L)
    mismatch, bL, bH, delta, omega_L = best
    f = DoubleHopfField(bL + 1j * omega_L, bH + 1j * omega_H, PAPER_TABLE5)
    hc = hopf_cycle(f)
    high = orbit_from_guess(f, hc.z0, hc.period)
    state = min(phase_locked_states(f), key=lambda s: abs(s.r_L - rL))
    mixed = orbit_from_guess(f, state.z0, state.period)
    return {"unfolding": [bL, bH, delta], "omega_hat": [omega_L, omega_H], "delta_mismatch": mismatch,
            "largest_nontrivial_modulus": [high.largest_nontrivial_modulus, mixed.largest_nontrivial_modulus],
            "period_ratio": mixed.period / high.period}


def eq51_point(card: Card, beta: float = 0.25, progress=None):
    """The Eq. (51) analogue (module docstring): (WingPoint, point_info, restoring force, P0 point).

    Raises InputError when Newton on the shifted conditions does not converge.
    """
    from zfold_mbs.bifurcation import resonant_point
    from zfold_mbs.bifurcation.direct import DirectDescriptor
    from zfold_mbs.bifurcation.resonant import BOX_WIDTHS
    from zfold_mbs.structure.restoring import restoring_force

    say = progress or (lambda m: None)
    say("locating the 1:2 double-Hopf point P0 (Eq. 38, 80)")
    rp = resonant_point(card)
    rf = restoring_force(rp.card, beta=beta)
    m0 = nonlinear_model(rp.coupled, rp.speed, rf, WingPoint(rp.offset, rp.fold_deg, rp.vstar))
    nf0 = wing_normal_form(m0, rp.eigenvalues["L"], rp.eigenvalues["H"])
    target = np.array([TARGET_BETA_L, -nf0.coefficients["a_HH"].real * TARGET_R_H**2, TARGET_DELTA])
    say(f"Eq. (51) analogue: Newton on (beta_L, beta_H, delta) = {target.tolist()}")
    direct = DirectDescriptor(card, rp.eigenvalues)
    # ftol 1e-9 omega_0, as the polish of P0 itself (bifurcation.resonant): the conditions are
    # eigenvalue real parts and a detuning evaluated to ~1e-11 (round-off of the direct descriptor;
    # a 1e-12 change of the primitives left |F| = 4e-11 after the last step), so 1e-11 sat at that
    # floor and failed on round-off alone
    res = newton_scaled(lambda x: direct.conditions(x) - target, rp.x, jac=direct.jacobian,
                        scale=np.array(BOX_WIDTHS), ftol=1e-9, xtol=1e-12, max_iter=10)
    if not res.converged:
        raise SolverError(f"point: Newton on the shifted conditions did not converge (|F| {res.residual:.3g})")
    pairs = direct.pairs(res.x)
    e, phi, v = (float(t) for t in res.x)
    point = WingPoint(e, math.degrees(phi), v)
    info = {**point.to_dict(), "speed_m_s": direct.speed(v), "target_unfolding": target.tolist(),
            "unfolding": [float(u) for u in pairs.conditions],
            "p0": {"offset": rp.offset, "fold_deg": rp.fold_deg, "vstar": rp.vstar, "speed_m_s": rp.speed}}
    return point, info, rf, pairs.eigenvalues


def wing_orbits_study(card: Card, beta: float = 0.25, *, n_periods: int = N_PERIODS,
                      progress=None) -> WingOrbits:
    """Point, normal form, both orbits with Floquet data, the 26-state check and the hinge sweep."""
    from zfold_mbs.nonlinear.hinge_sweep import hinge_sweep

    say = progress or (lambda m: None)
    timings = {}
    t0 = time.perf_counter()
    point, info, rf, eig = eq51_point(card, beta, say)
    model = wing_point_model(card, point, beta=beta, restoring=rf)
    ev = np.linalg.eigvals(np.linalg.solve(model.E, model.L))
    near = lambda lam: complex(ev[np.argmin(np.abs(ev - lam))])  # noqa: E731
    wnf = wing_normal_form(model, near(eig["L"]), near(eig["H"]))
    timings["point_and_normal_form"] = time.perf_counter() - t0
    say("shooting both orbits and Floquet multipliers (Eq. 50, 52)")
    t = time.perf_counter()
    high, mixed = wing_orbits(wnf)
    timings["shooting"] = time.perf_counter() - t
    say(f"26-state model on each orbit for {n_periods} periods")
    t = time.perf_counter()
    high = WingOrbit(high.kind, high.orbit, high.reference, check_26_state(wnf, high.orbit, n_periods))
    mixed = WingOrbit(mixed.kind, mixed.orbit, mixed.reference, check_26_state(wnf, mixed.orbit, n_periods))
    timings["check_26_state"] = time.perf_counter() - t
    say("cubic-hinge sweep (Sec. VII, Eq. 53)")
    t = time.perf_counter()
    sweep = hinge_sweep(wnf)
    timings["hinge_sweep"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    return WingOrbits(info, wnf, high, mixed, sweep, timings)
