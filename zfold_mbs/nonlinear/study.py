"""The local nonlinear study of the wing: normal form at P0, quotient and reconstruction at P0 and P_s.

Steps (paper Sec. V B-C, VI A, Appendix D):

1. the resonant point P0 (``zfold_mbs.bifurcation.resonant_point``, Eq. 38-39), or a given
   point (then L and H are its two least-damped oscillatory pairs, L the lower);
2. the condensed restoring force from Exudyn (``zfold_mbs.structure.restoring``) and its
   check against the exact condensed force along the working-amplitude direction;
3. the 26-state model (Eq. 40) and its 1:2 normal form (Eq. 44) at P0 (Table 5, invariants);
4. the hinge multipliers beta = 0, 0.25, 0.762, 1.5 (Sec. VII): c, d unchanged, cubic ones move;
5. the offset point P_s and its own normal form; the quotient dynamics (Eq. 46) there;
6. reconstruction of B3 tip twist, theta12, theta23 at P0 and P_s (Eq. 47-49, Table 6).

P_s (a declared choice; the paper places its P_s at about (+0.0018, -0.04 deg, +0.5 % U) from
its P0, Eq. 39, 51): P0 + (``PS_OFFSET_STEP`` in eps_A, 0 in phi, ``PS_SPEED_FACTOR`` in V*),
i.e. the same displacement in offset and speed. There the two pairs are detuned and slowly
growing. The P_s model uses the wake coordinates of P0 (the common coordinates of Eq. 35:
its full-order wake projected with P0's balanced basis), so that its eigenvectors can be
phased against P0's by Eq. (79) and P0's parameterization applies to its states. Two normal
forms are compared with the 26-state model at P_s: its own (computed at P_s, Eq. 79 gauge),
and P0's unfolded (P0's K^[3] and nonlinear coefficients, linear part moved to P_s's
eigenvalues), the paper's procedure ("Table 5 gives the numerical values used in all
subsequent integrations") and the more demanding test of the local model. The quotient
dynamics (Figs. 16-17) and Fig. 19 use the unfolded form.

Working amplitude of the restoring-force check: the q part of x = 2 rho_work Re(v_L + v_H),
both pairs at |z| = 1 (B3 tip twist 1 deg from L alone); amplitudes ``CHECK_FACTORS`` times it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from zfold_mbs.card import Card
from zfold_mbs.errors import InputError
from zfold_mbs.nonlinear.model import NonlinearModel, WingPoint, nonlinear_model, wing_point_model
from zfold_mbs.nonlinear.normal_form import (COEFFICIENT_NAMES, PAPER_TABLE5, WingNormalForm, invariants,
                                             unfolded, wing_normal_form)
from zfold_mbs.nonlinear.reconstruction import Z0, Reconstruction, reconstruct
from zfold_mbs.structure.restoring import RestoringCheck, restoring_force, restoring_force_check

__all__ = ["BETAS", "CHECK_FACTORS", "NormalFormStudy", "PAPER_TABLE6", "PS_OFFSET_STEP", "PS_SPEED_FACTOR",
           "normal_form_study"]

PS_OFFSET_STEP = 0.002
PS_SPEED_FACTOR = 1.005
CHECK_FACTORS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
BETAS = (0.0, 0.25, 0.762, 1.5)
#: the paper's Table 6: (point, observation) -> (e2 [%], e_inf [deg]); docs/references.md
PAPER_TABLE6 = {
    ("P0", "B3 tip twist"): (0.06432, 1.0168e-5), ("P0", "theta12"): (0.02014, 2.6231e-7),
    ("P0", "theta23"): (0.02840, 7.8372e-7), ("Ps", "B3 tip twist"): (0.75857, 8.6982e-5),
    ("Ps", "theta12"): (1.04268, 7.6443e-6), ("Ps", "theta23"): (0.91977, 1.7335e-5),
}


@dataclass(frozen=True, eq=False)
class NormalFormStudy:
    """Everything ``zfold normal-form`` reports.

    Attributes
    ----------
    point_info : dict                  the ``point`` entry (as in double_hopf.json)
    p0, ps : WingNormalForm            normal forms at P0 and P_s
    check : RestoringCheck             r(q) vs the exact condensed Exudyn force
    beta_sweep : {beta: coefficients}  Sec. VII
    rec_p0, rec_ps : Reconstruction    Eq. (47-49) with each point's own normal form
    ps_unfolded : WingNormalForm        P0's normal form unfolded to P_s's eigenvalues
    rec_ps_unfolded : Reconstruction    the 26-state model at P_s against it
    """

    point_info: dict
    p0: WingNormalForm
    ps: WingNormalForm
    check: RestoringCheck
    beta_sweep: dict
    rec_p0: Reconstruction
    rec_ps: Reconstruction
    ps_unfolded: WingNormalForm
    rec_ps_unfolded: Reconstruction
    check_direction: np.ndarray
    timings: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        pair = lambda z: [float(np.real(z)), float(np.imag(z))]  # noqa: E731
        doc = {"point": self.point_info}
        doc.update(self.p0.to_dict())
        doc["paper_table5"] = {k: pair(v) for k, v in PAPER_TABLE5.items()}
        inv = invariants(PAPER_TABLE5)
        doc["paper_invariants"] = {"I1": pair(inv["I1"]), "I2": pair(inv["I2"]), "I3": float(inv["I3"].real)}
        doc["restoring_force_check"] = {
            **self.check.to_dict(),
            "amplitudes_meaning": "multiples of the working amplitude q_work (q part of 2 rho_work Re(v_L + v_H))",
            "q_work": self.check_direction.tolist(),
            "q_work_labels": list(self.p0.model.restoring.labels),
            "step_error": self.p0.model.restoring.step_error,
            "hinge_cubic_N_m_per_rad3": self.p0.model.restoring.hinge_cubic.tolist(),
        }
        doc["beta_sweep"] = {f"{b:g}": {k: pair(v[k]) for k in COEFFICIENT_NAMES}
                             for b, v in self.beta_sweep.items()}
        rows = []
        for name, nf_name, wnf, rec in (("P0", "own", self.p0, self.rec_p0),
                                        ("Ps", "P0 unfolded", self.ps_unfolded, self.rec_ps_unfolded),
                                        ("Ps", "own", self.ps, self.rec_ps)):
            pt = wnf.model.point
            for r in rec.rows():
                rows.append({"point": name, "normal_form": nf_name, "offset": pt.offset, "fold_deg": pt.fold_deg,
                             "vstar": pt.vstar, **r})
        doc["reconstruction"] = rows
        rL, rH, psi = self.rec_ps_unfolded.quotient
        doc["ps"] = {"point": self.ps.model.point.to_dict(),
                     "eigenvalues_hat": {k: pair(v) for k, v in self.ps.eigenvalues_hat.items()},
                     "detuning_hat": self.ps.normal_form.detuning,
                     "coefficients_own": {k: pair(self.ps.coefficients[k]) for k in COEFFICIENT_NAMES},
                     "invariants_own": {k: pair(v) for k, v in invariants(self.ps.coefficients).items()},
                     "quotient_start": [float(rL[0]), float(rH[0]), float(psi[0])],
                     "quotient_end": [float(rL[-1]), float(rH[-1]), float(psi[-1])]}
        doc["record"] = {"samples": int(self.rec_p0.times.size), "duration_s": float(self.rec_p0.times[-1]),
                         "z0": [pair(z) for z in Z0]}
        doc["timings_s"] = dict(self.timings)
        return doc


def _least_damped_pairs(model: NonlinearModel) -> tuple[complex, complex]:
    ev = np.linalg.eigvals(np.linalg.solve(model.E, model.L))
    osc = ev[ev.imag > 1e-6 * model.omega0]
    if osc.size < 2:
        raise InputError("point: fewer than two oscillatory pairs")
    two = osc[np.argsort(np.abs(osc.real) / np.abs(osc))[:2]]
    lo, hi = sorted(two, key=lambda z: z.imag)
    return complex(lo), complex(hi)


def _nearest(model: NonlinearModel, lam: complex) -> complex:
    ev = np.linalg.eigvals(np.linalg.solve(model.E, model.L))
    return complex(ev[np.argmin(np.abs(ev - lam))])


def normal_form_study(card: Card, beta: float = 0.25, point: WingPoint | None = None, *,
                      progress=None) -> NormalFormStudy:
    """Run the study (module docstring). ``progress(msg)`` is called before each step."""
    import time

    say = progress or (lambda msg: None)
    timings = {}
    t0 = time.perf_counter()
    rf = None
    if point is None:
        from zfold_mbs.bifurcation import resonant_point

        say("locating the 1:2 double-Hopf point (Eq. 38, 80)")
        rp = resonant_point(card)
        point = WingPoint(rp.offset, rp.fold_deg, rp.vstar)
        point_info = rp.to_dict()
        say("condensed restoring force from Exudyn (App. D)")
        rf = restoring_force(rp.card, beta=beta)
        model = nonlinear_model(rp.coupled, rp.speed, rf, point)
        lam_L, lam_H = rp.eigenvalues["L"], rp.eigenvalues["H"]
    else:
        say("condensed restoring force from Exudyn (App. D)")
        model = wing_point_model(card, point, beta=beta)
        rf = model.restoring
        lam_L, lam_H = _least_damped_pairs(model)
        point_info = {**point.to_dict(), "speed_m_s": model.speed,
                      "beta_L_per_s": lam_L.real, "beta_H_per_s": lam_H.real,
                      "omega_L_rad_s": lam_L.imag, "omega_H_rad_s": lam_H.imag,
                      "frequency_ratio_L": lam_L.imag / model.omega0, "frequency_ratio_H": lam_H.imag / model.omega0,
                      "detuning": (lam_H.imag - 2 * lam_L.imag) / model.omega0}
    timings["point_and_model"] = time.perf_counter() - t0

    say("1:2 normal form at P0 (Eq. 41-44)")
    t = time.perf_counter()
    p0 = wing_normal_form(model, lam_L, lam_H)
    sweep = {b: wing_normal_form(model.with_beta(b), lam_L, lam_H, rho=p0.rho_work).coefficients for b in BETAS}
    timings["normal_form"] = time.perf_counter() - t

    say("restoring force vs exact condensed Exudyn force")
    t = time.perf_counter()
    V = p0.normal_form.manifold.V
    d = 2.0 * p0.rho_work * np.real(V[: model.n_q, 0] + V[: model.n_q, 2])
    check = restoring_force_check(model.restoring, d, CHECK_FACTORS)
    timings["restoring_check"] = time.perf_counter() - t

    say("offset point P_s and its normal form")
    t = time.perf_counter()
    ps_point = WingPoint(point.offset + PS_OFFSET_STEP, point.fold_deg, point.vstar * PS_SPEED_FACTOR)
    ps_model = wing_point_model(card, ps_point, beta=beta, restoring=rf, wake_basis=model.coupled.wake_basis)
    lam_Ls, lam_Hs = _nearest(ps_model, lam_L), _nearest(ps_model, lam_H)
    W = p0.normal_form.manifold.W
    reference = ((V[:, 0], W[:, 0]), (V[:, 2], W[:, 2]))  # Eq. (79) against P0's pairs
    ps = wing_normal_form(ps_model, lam_Ls, lam_Hs, reference=reference)
    ps_unf = unfolded(p0, ps_model, lam_Ls, lam_Hs)
    timings["ps_model"] = time.perf_counter() - t

    say("reconstruction at P0 and P_s (Eq. 47-49)")
    t = time.perf_counter()
    rec_p0 = reconstruct(p0)
    rec_ps = reconstruct(ps)
    rec_unf = reconstruct(ps_unf)
    timings["reconstruction"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    return NormalFormStudy(point_info=point_info, p0=p0, ps=ps, check=check, beta_sweep=sweep,
                           rec_p0=rec_p0, rec_ps=rec_ps, ps_unfolded=ps_unf, rec_ps_unfolded=rec_unf,
                           check_direction=d, timings=timings)
