"""Accuracy figures and timings of analyses.normal_form on constructed systems.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/normal_form.py

Prints: the error of the recovered coefficients (Stuart-Landau in 6-D, 1:2 in
10-D against the reparameterized construction), the Eq. (41b) residual and
reconstruction-error slopes, and the time of one double-Hopf normal form of a
random 26-state system (the paper's model size) with tensor and callable maps.

``--wing``: instead, the whole wing study of ``zfold normal-form`` on the
baseline card (target <= 120 s on 2 cores), stage by stage: resonant point
and 26-state model, restoring tensors, normal form and beta sweep, the
restoring-force check, P_s, reconstruction, figures.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "analyses"))
import _normal_form_models as models  # noqa: E402
import test_normal_form as t  # noqa: E402

from analyses.normal_form import double_hopf_normal_form, hopf_normal_form  # noqa: E402


def main() -> None:
    for a in (0.0, 0.05):
        s_ = models.stuart_landau_system(a, seed=3, n=6)
        nf = hopf_normal_form(s_.E, s_.L, s_.F2, s_.F3, 1j)
        err = abs(t.to_construction(nf.coefficient, 0, (2, 1), t.scales(s_, nf.manifold)) + 1)
        print(f"Stuart-Landau 6-D a={a}: |l + 1| = {err:.2e}")
    for lam_L, lam_H in ((1j, 2j), (0.02 + 1j, -0.01 + 2.03j)):
        s_ = models.one_two_system(t.COEFFS, lam_L, lam_H, seed=7)
        nf = double_hopf_normal_form(s_.E, s_.L, s_.F2, s_.F3, lam_L, lam_H)
        ref = t.predicted_one_two(s_, nf.manifold, t.COEFFS, (lam_L, lam_H))
        err = max(abs(nf.coefficients[k] - ref[k]) for k in ref)
        print(f"1:2 10-D lam_H={lam_H}: max coefficient error = {err:.2e}")
    s_ = models.one_two_system(t.COEFFS, 1j, 2j, seed=11)
    nf = double_hopf_normal_form(s_.E, s_.L, s_.F2, s_.F3, 1j, 2j)
    inv = t.invariants(nf.coefficients)
    ref = t.invariants(t.COEFFS)
    print(f"1:2 invariants: max relative error = {np.max(np.abs(inv - ref) / np.abs(ref)):.2e}")

    s_ = models.one_two_system(t.COEFFS, 0.02 + 1j, -0.01 + 2.03j, seed=7)
    nf = double_hopf_normal_form(s_.E, s_.L, s_.F2, s_.F3, 1j, 2j)
    z0 = np.array([0.8 + 0.3j, 0.8 - 0.3j, -0.2 + 0.5j, -0.2 - 0.5j])
    eps = np.logspace(-2.5, -1, 7)
    res = [np.linalg.norm(nf.invariance_residual(e * z0)) for e in eps]
    print(f"Eq. (41b) residual slope = {np.polyfit(np.log(eps), np.log(res), 1)[0]:.3f}")

    eps = np.array([0.01, 0.02, 0.04])
    errs = t.reconstruction_errors(eps)
    print("reconstruction max error at eps", eps, "=", np.array2string(errs, precision=3),
          f"slope = {np.polyfit(np.log(eps), np.log(errs), 1)[0]:.3f}")

    rng = np.random.default_rng(0)
    n = 26
    P = rng.standard_normal((n, n)) + 3 * np.eye(n)
    J = np.zeros((n, n))
    J[:2, :2] = [[0, -1], [1, 0]]
    J[2:4, 2:4] = [[0, -2], [2, 0]]
    J[4:, 4:] = models._stable_block(rng, n - 4)
    E = np.eye(n) + 0.3 * rng.standard_normal((n, n))
    L = E @ P @ J @ np.linalg.inv(P)
    T2 = models.random_symmetric(rng, n, 2, 1.0)
    T3 = models.random_symmetric(rng, n, 3, 1.0)
    maps = {"tensor": (T2, T3),
            "callable": (lambda x, y: np.einsum("ijk,j,k->i", T2, x, y),
                         lambda x, y, z: np.einsum("ijkl,j,k,l->i", T3, x, y, z))}
    for label, (F2, F3) in maps.items():
        start = time.perf_counter()
        double_hopf_normal_form(E, L, F2, F3, 1j, 2j)
        print(f"26-state 1:2 normal form ({label} maps): {time.perf_counter() - start:.3f} s")


def wing() -> None:
    import tempfile

    from zfold_mbs.card import load_card
    from zfold_mbs.nonlinear.figures import write_figures
    from zfold_mbs.nonlinear.study import normal_form_study
    from zfold_mbs.structure.restoring import restoring_force

    card = load_card(Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml")
    start = time.perf_counter()
    rf = restoring_force(card, beta=0.25)
    print(f"restoring tensors alone: {time.perf_counter() - start:.2f} s (step error {rf.step_error:.1e})")
    start = time.perf_counter()
    study = normal_form_study(card, beta=0.25)
    for k, v in study.timings.items():
        print(f"  {k:18s} {v:7.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        write_figures(study, Path(tmp))
        print(f"  {'figures':18s} {time.perf_counter() - t:7.2f} s")
    print(f"whole wing normal-form study: {time.perf_counter() - start:.1f} s (target <= 120 s)")
    print(f"observed order of the restoring force: {study.check.observed_order:.3f}")
    print("e2 [%] at P0:", np.array2string(study.rec_p0.e2_percent, precision=5),
          " at P_s (P0 unfolded):", np.array2string(study.rec_ps_unfolded.e2_percent, precision=5),
          " at P_s (own):", np.array2string(study.rec_ps.e2_percent, precision=5))


if __name__ == "__main__":
    wing() if "--wing" in sys.argv[1:] else main()
