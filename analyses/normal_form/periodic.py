"""Periodic orbits of the 1:2 double-Hopf normal form and their Floquet multipliers (Eq. 44, 46, 50, 52).

The field is Eq. (44a-b) in scaled coordinates z = (z_L, z_H), ' = d/dtau:

    z_L' = lam_L z_L + c conj(z_L) z_H + a_LL z_L |z_L|^2 + a_LH z_L |z_H|^2
    z_H' = lam_H z_H + d z_L^2         + a_HL z_H |z_L|^2 + a_HH z_H |z_H|^2

(lam = beta_hat + i omega_hat). It is shot in the real coordinates
x = [Re z_L, Re z_H, Im z_L, Im z_H] (``analyses.orbits.to_real``) with the
exact Jacobian (:meth:`DoubleHopfField.jacobian`) by
``analyses.shooting.shoot_periodic`` (Eq. 50, Poincare phase condition
through the guess) and its monodromy gives the multipliers (Eq. 52).

Two families (Sec. VI B)
------------------------
The field commutes with z_L -> e^{ia} z_L, z_H -> e^{2ia} z_H, so both
families are relative equilibria, and have closed forms this module uses
as guesses and as independent checks:

* **high-frequency dominant**: the plane z_L = 0 is invariant and carries the
  Hopf cycle z_H = r_H e^{i Omega tau} with

      r_H^2 = -beta_H / Re a_HH,   Omega = omega_H + Im(a_HH) r_H^2,   T = 2 pi / Omega;

  radial multiplier exp(-2 beta_H T) (d r_H'/d r_H = beta_H + 3 Re a_HH r_H^2
  = -2 beta_H). Transverse: the linearized z_L equation on the cycle,
  z_L' = (lam_L + a_LH r_H^2) z_L + c r_H e^{i Omega tau} conj(z_L), becomes
  autonomous for w = z_L e^{-i Omega tau / 2}:

      w' = mu w + kappa conj(w),   mu = lam_L + a_LH r_H^2 - i Omega / 2,   kappa = c r_H,

  with exponents s = Re mu +- sqrt(|kappa|^2 - (Im mu)^2); after one period
  z_L(T) = e^{i pi} w(T), so the two L multipliers are -exp(s T)
  (:func:`hopf_cycle`).
* **mixed phase locked**: fixed points (r_L, r_H, psi), r_L, r_H > 0, of the
  quotient Eq. (46) (:func:`phase_locked_states`); the orbit turns with
  theta_L' = omega_L + Im(a_LL) r_L^2 + Im(a_LH) r_H^2 + r_H Im(c e^{i psi}),
  T = 2 pi / theta_L', psi constant along it, and the nontrivial multipliers
  are exp(T eig J_q), J_q the Jacobian of Eq. (46) at the fixed point.

In exact arithmetic the mixed orbit keeps psi constant; the reported
resonant-phase interval (max - min of psi over one period of the shot orbit)
measures the integration and shooting error (the paper reports 0.019 rad).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

from analyses.errors import AnalysisFailure, AnalysisInputError
from analyses.floquet import FloquetResult, floquet_from_monodromy
from analyses.normal_form.quotient import polar_quotient
from analyses.orbits import integrate_field, to_complex, to_real
from analyses.shooting import shoot_periodic

__all__ = ["DoubleHopfField", "HopfCycle", "NormalFormOrbit", "PhaseLockedState", "hopf_cycle",
           "orbit_from_guess", "phase_locked_states", "quotient_jacobian",
           "unfolding_for_amplitudes"]

COEFFICIENTS = ("c", "d", "a_LL", "a_LH", "a_HL", "a_HH")


@dataclass(frozen=True)
class DoubleHopfField:
    """Eq. (44a-b) with scaled eigenvalues lam_L, lam_H and coefficients {c, d, a_LL, a_LH, a_HL, a_HH}.

    Calling it on complex z (2,) gives z' (2,); :meth:`real` and :meth:`jacobian`
    act on x = [Re z_L, Re z_H, Im z_L, Im z_H] (4,).
    """

    lam_L: complex
    lam_H: complex
    coefficients: dict

    def __post_init__(self):
        missing = set(COEFFICIENTS) - set(self.coefficients)
        if missing:
            raise AnalysisInputError(f"coefficients lack {sorted(missing)}")
        values = [self.lam_L, self.lam_H, *(self.coefficients[k] for k in COEFFICIENTS)]
        if not all(np.isfinite(complex(v)) for v in values):
            raise AnalysisInputError("eigenvalues and coefficients must be finite")
        object.__setattr__(self, "coefficients", {k: complex(self.coefficients[k]) for k in COEFFICIENTS})
        object.__setattr__(self, "lam_L", complex(self.lam_L))
        object.__setattr__(self, "lam_H", complex(self.lam_H))

    @property
    def detuning(self) -> float:
        """delta_hat = omega_H - 2 omega_L (scaled)."""
        return self.lam_H.imag - 2.0 * self.lam_L.imag

    def __call__(self, z) -> np.ndarray:
        k = self.coefficients
        zL, zH = z[0], z[1]
        aL, aH = abs(zL) ** 2, abs(zH) ** 2
        return np.array([self.lam_L * zL + k["c"] * np.conj(zL) * zH + (k["a_LL"] * aL + k["a_LH"] * aH) * zL,
                         self.lam_H * zH + k["d"] * zL ** 2 + (k["a_HL"] * aL + k["a_HH"] * aH) * zH])

    def real(self, x) -> np.ndarray:
        """The real field (4,) at x (4,)."""
        return to_real(self(to_complex(x)))

    def jacobian(self, x) -> np.ndarray:
        """Exact real Jacobian (4, 4) at x (4,): with A = dN/dz, B = dN/dconj(z),
        J = [[Re(A+B), -Im(A-B)], [Im(A+B), Re(A-B)]]."""
        k = self.coefficients
        zL, zH = to_complex(x)
        cL, cH = np.conj(zL), np.conj(zH)
        aL, aH = abs(zL) ** 2, abs(zH) ** 2
        A = np.array([[self.lam_L + 2 * k["a_LL"] * aL + k["a_LH"] * aH, k["c"] * cL + k["a_LH"] * zL * cH],
                      [2 * k["d"] * zL + k["a_HL"] * zH * cL, self.lam_H + k["a_HL"] * aL + 2 * k["a_HH"] * aH]])
        B = np.array([[k["c"] * zH + k["a_LL"] * zL ** 2, k["a_LH"] * zL * zH],
                      [k["a_HL"] * zH * zL, k["a_HH"] * zH ** 2]])
        P, Q = A + B, A - B
        return np.block([[P.real, -Q.imag], [P.imag, Q.real]])

    def quotient(self, r_L, r_H, psi):
        """(r_L', r_H', psi') of Eq. (46)."""
        return polar_quotient(self.coefficients, self.lam_L.real, self.lam_H.real, self.detuning, r_L, r_H, psi)

    def theta_L_rate(self, r_L: float, r_H: float, psi: float) -> float:
        """theta_L' on a phase-locked state (module docstring)."""
        k = self.coefficients
        return float(self.lam_L.imag + k["a_LL"].imag * r_L**2 + k["a_LH"].imag * r_H**2
                     + r_H * (k["c"] * np.exp(1j * psi)).imag)


@dataclass(frozen=True)
class HopfCycle:
    """Closed form of the high-frequency-dominant orbit (module docstring).

    r_H, omega (= Omega), period [tau]; multipliers (4,) complex: trivial 1,
    radial exp(-2 beta_H T), the two L multipliers -exp(s T); z0 = (0, r_H).
    """

    r_H: float
    omega: float
    period: float
    multipliers: np.ndarray
    l_exponents: np.ndarray

    @property
    def z0(self) -> np.ndarray:
        return np.array([0.0, self.r_H], dtype=complex)


def hopf_cycle(field: DoubleHopfField) -> HopfCycle:
    """The Hopf cycle in z_L = 0 and its multipliers in closed form.

    Raises AnalysisInputError when -beta_H / Re a_HH <= 0 (no cycle) or Omega <= 0.
    """
    a = field.coefficients["a_HH"]
    bH = field.lam_H.real
    if a.real == 0 or not -bH / a.real > 0:
        raise AnalysisInputError(f"no high-frequency cycle: -beta_H / Re a_HH = {-bH / a.real if a.real else np.inf:.3g}"
                                 " must be positive")
    r2 = -bH / a.real
    omega = field.lam_H.imag + a.imag * r2
    if not omega > 0:
        raise AnalysisInputError(f"high-frequency cycle has non-positive frequency {omega:.3g}")
    T = 2 * math.pi / omega
    mu = field.lam_L + field.coefficients["a_LH"] * r2 - 0.5j * omega
    kappa = field.coefficients["c"] * math.sqrt(r2)
    root_ = np.sqrt(complex(abs(kappa) ** 2 - mu.imag**2))
    s = np.array([mu.real + root_, mu.real - root_])
    mult = np.r_[1.0, math.exp(-2 * bH * T), -np.exp(s * T)].astype(complex)
    return HopfCycle(math.sqrt(r2), omega, T, mult, s)


@dataclass(frozen=True)
class PhaseLockedState:
    """A fixed point of Eq. (46) with r_L, r_H > 0: amplitudes, psi [rad], theta_L' and period [tau],
    the quotient Jacobian (3, 3) and its residual max|Eq. 46|."""

    r_L: float
    r_H: float
    psi: float
    theta_rate: float
    period: float
    jacobian: np.ndarray
    residual: float

    @property
    def z0(self) -> np.ndarray:
        """A point on the orbit: theta_L = 0, theta_H = psi."""
        return np.array([self.r_L, self.r_H * np.exp(1j * self.psi)])

    @property
    def multipliers(self) -> np.ndarray:
        """(4,): 1 and exp(T eig J_q)."""
        return np.r_[1.0, np.exp(np.linalg.eigvals(self.jacobian) * self.period)].astype(complex)


def quotient_jacobian(field: DoubleHopfField, r_L: float, r_H: float, psi: float, h: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian (3, 3) of Eq. (46) in (r_L, r_H, psi); steps h * max(r, 1e-3)."""
    x = np.array([r_L, r_H, psi], dtype=float)
    steps = h * np.array([max(r_L, 1e-3), max(r_H, 1e-3), 1.0])
    J = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = steps[j]
        fp = np.array(field.quotient(*(x + e)), dtype=float)
        fm = np.array(field.quotient(*(x - e)), dtype=float)
        J[:, j] = (fp - fm) / (2 * steps[j])
    return J


def phase_locked_states(field: DoubleHopfField, r_max: float = 2.0, r_min: float = 1e-4,
                        n_grid: int = 7, tol: float = 1e-13) -> list[PhaseLockedState]:
    """All fixed points of Eq. (46) with r_min < r_L, r_H < r_max found from a grid of starts.

    Multi-start root finding in (log r_L, log r_H, psi) over an n_grid^3 grid
    (log-spaced amplitudes, uniform psi); roots with max|Eq. 46| <= tol * scale
    (scale = the largest |beta|, |delta|) are kept, duplicates merged.
    Returns the states sorted by r_L.
    """
    scale = max(abs(field.lam_L.real), abs(field.lam_H.real), abs(field.detuning), 1e-300)

    lo, hi = math.log(r_min) - 5.0, math.log(r_max) + 5.0

    def g(u):
        if not np.all(np.isfinite(u)) or np.any(u[:2] < lo) or np.any(u[:2] > hi):
            return np.full(3, 1e30)
        rL, rH = np.exp(u[:2])
        f = np.array(field.quotient(rL, rH, u[2]), dtype=float)
        return np.array([f[0] / rL, f[1] / rH, f[2]]) / scale

    found: list[PhaseLockedState] = []
    amps = np.geomspace(r_min * 10, r_max / 2, n_grid)
    for rL in amps:
        for rH in amps:
            for psi in np.linspace(0, 2 * math.pi, n_grid, endpoint=False):
                sol = root(g, [math.log(rL), math.log(rH), psi], method="hybr", tol=1e-14)
                if not np.all(np.isfinite(sol.x)):
                    continue
                rl, rh = np.exp(sol.x[:2])
                if not (r_min < rl < r_max and r_min < rh < r_max):
                    continue
                res = float(np.max(np.abs(field.quotient(rl, rh, sol.x[2]))))
                if res > tol * scale:
                    continue
                ps = float(np.mod(sol.x[2], 2 * math.pi))
                if any(abs(s.r_L - rl) < 1e-7 * rl and abs(s.r_H - rh) < 1e-7 * rh
                       and abs(np.angle(np.exp(1j * (s.psi - ps)))) < 1e-7 for s in found):
                    continue
                rate = field.theta_L_rate(rl, rh, ps)
                if not rate > 0:
                    continue
                found.append(PhaseLockedState(float(rl), float(rh), ps, rate, 2 * math.pi / rate,
                                              quotient_jacobian(field, rl, rh, ps), res))
    return sorted(found, key=lambda s: s.r_L)


@dataclass(frozen=True)
class NormalFormOrbit:
    """A shot periodic orbit of Eq. (44) with its Floquet data (Eq. 50, 52, Table 7).

    Attributes
    ----------
    z0 : (2,) complex, (z_L, z_H) at tau = 0 (on the phase section).
    period : T [tau].
    residual : Newton shooting residual ||Phi_T(x0) - x0||_inf.
    closure : independent relative endpoint closure (``shoot_periodic``).
    floquet : the orbit's :class:`~analyses.floquet.FloquetResult` (4 multipliers, trivial index).
    tau, z : (m,), (m, 2) one period sampled (for figures and peaks).
    iterations : Newton iterations.
    """

    z0: np.ndarray
    period: float
    residual: float
    closure: float
    floquet: FloquetResult
    tau: np.ndarray
    z: np.ndarray
    iterations: int

    @property
    def multipliers(self) -> np.ndarray:
        """(4,) complex Floquet multipliers."""
        return self.floquet.multipliers

    @property
    def trivial_distance(self) -> float:
        """|rho_trivial - 1|."""
        return float(abs(self.floquet.trivial_multiplier - 1.0))

    @property
    def largest_nontrivial_modulus(self) -> float:
        return self.floquet.largest_nontrivial_modulus

    @property
    def peak_amplitudes(self) -> tuple[float, float]:
        """(max r_L, max r_H) over the sampled period."""
        r = np.abs(self.z)
        return float(r[:, 0].max()), float(r[:, 1].max())

    @property
    def psi(self) -> np.ndarray:
        """Resonant phase theta_H - 2 theta_L (m,) [rad], unwrapped about its first sample."""
        p = np.angle(self.z[:, 1]) - 2 * np.angle(self.z[:, 0])
        return p[0] + np.angle(np.exp(1j * (p - p[0])))

    @property
    def psi_interval(self) -> float:
        """max - min of psi over the period [rad] (undefined -> nan when z_L vanishes)."""
        if np.min(np.abs(self.z[:, 0])) == 0 or np.min(np.abs(self.z[:, 1])) == 0:
            return float("nan")
        p = self.psi
        return float(p.max() - p.min())


def orbit_from_guess(field: DoubleHopfField, z0, period: float, *, samples: int = 801,
                     tol: float = 1e-10, max_iter: int = 10, rtol: float = 1e-12, atol: float = 1e-14) -> NormalFormOrbit:
    """Newton shooting (Eq. 50) from a guess z0 (2,) complex, period [tau], then Floquet (Eq. 52).

    tol: the residual floor is the flow error over one period (~1e-11 at rtol 1e-12
    over ~50 tau). A nontrivial multiplier rho near 1 makes M - I nearly singular: the
    orbit is then determined to ~ floor / |1 - rho| only (1e-7 at rho = 0.9998), the
    Newton corrections stall at that size, and the orbit is accepted when the residual
    is below tol * max(1, |x0|) (``shoot_periodic`` also asks the correction to be).

    Raises AnalysisFailure when Newton does not converge.
    """
    x0 = to_real(np.asarray(z0, dtype=complex))
    orb = shoot_periodic(field.real, x0, period, field.jacobian, tol=tol, rtol=rtol, atol=atol,
                         max_iter=max_iter)
    if not (orb.converged or orb.residual <= tol * max(1.0, float(np.max(np.abs(orb.x0))))):
        raise AnalysisFailure(f"shooting did not converge (residual {orb.residual:.3g} after "
                                 f"{orb.iterations} iterations)")
    fl = floquet_from_monodromy(orb.monodromy, orb.period, field.real(orb.x0))
    tau = np.linspace(0.0, orb.period, samples)
    traj = integrate_field(field.real, orb.x0, (0.0, orb.period), tau, jac=field.jacobian, rtol=rtol, atol=atol)
    return NormalFormOrbit(to_complex(orb.x0), orb.period, orb.residual, orb.closure, fl, tau,
                           to_complex(traj.x), orb.iterations)


def unfolding_for_amplitudes(coefficients: dict, r_H_high: float, r_L_mixed: float,
                             r_H_mixed: float) -> list[tuple[float, float, float, float]]:
    """Unfolding values (beta_L, beta_H, delta) at which Eq. (44) has a high-frequency cycle of
    amplitude r_H_high and a phase-locked state (r_L_mixed, r_H_mixed).

    beta_H = -Re(a_HH) r_H_high^2 (the Hopf cycle); then Eq. (46b) = 0 fixes
    Re(d e^{-i psi}), i.e. psi = arg d +- arccos(.) (two branches), Eq. (46a) = 0
    gives beta_L and Eq. (46c) = 0 gives delta. The frequencies themselves are not
    fixed by these conditions (only their detuning delta enters Eq. 46).

    Returns [(beta_L, beta_H, delta, psi), ...] for the branches that exist (0 or 2).
    """
    k = {n: complex(coefficients[n]) for n in COEFFICIENTS}
    for name, v in (("r_H_high", r_H_high), ("r_L_mixed", r_L_mixed), ("r_H_mixed", r_H_mixed)):
        if not (np.isfinite(v) and v > 0):
            raise AnalysisInputError(f"{name} must be positive, got {v}")
    bH = -k["a_HH"].real * r_H_high**2
    rL, rH = r_L_mixed, r_H_mixed
    value = -rH * (bH + k["a_HL"].real * rL**2 + k["a_HH"].real * rH**2) / rL**2
    if abs(value) > abs(k["d"]):
        return []
    nu_L = k["a_HL"].imag - 2 * k["a_LL"].imag
    nu_H = k["a_HH"].imag - 2 * k["a_LH"].imag
    out = []
    for sign in (1.0, -1.0):
        psi = float(np.angle(k["d"]) + sign * math.acos(value / abs(k["d"])))
        ce, de = k["c"] * np.exp(1j * psi), k["d"] * np.exp(-1j * psi)
        bL = -(k["a_LL"].real * rL**2 + k["a_LH"].real * rH**2 + rH * ce.real)
        delta = -(nu_L * rL**2 + nu_H * rH**2 + rL**2 / rH * de.imag - 2 * rH * ce.imag)
        out.append((float(bL), float(bH), float(delta), float(np.mod(psi, 2 * math.pi))))
    return out
