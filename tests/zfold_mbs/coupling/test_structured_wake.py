"""Structured full-order wake of a real wing (coarse Goland): CoupledModel.wake_generator,
targeted pairs and the flutter speed against dense references (Eq. 19-22, 31)."""
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from analyses.descriptor import assemble
from analyses.eigen import TargetedSolver, eig_dense
from analyses.flutter import flutter_analysis
from zfold_mbs.card import load_card
from zfold_mbs.coupling.primitives import coupled_model

CARD = Path(__file__).resolve().parents[3] / "models" / "goland.toml"


@pytest.fixture(scope="module")
def wing():
    # Goland on a coarse grid: 8 x 4 panels, 40 wake rows of c/4 (10 chords): n_w = 320, n_q = 6
    card = load_card(CARD)
    grid = dataclasses.replace(card.grid, beam_elements=8, span_panels=8, chord_panels=4,
                               wake_rows=40, wake_spacing=0.25)
    return coupled_model(dataclasses.replace(card, grid=grid), reduce=False)


def test_wake_generator_is_the_full_order_wake(wing):
    g, p = wing.wake_generator, wing.full
    assert g.shifted_nilpotent and g.n == p.n_w == 320
    # sparse transport + rank-S feedback and B1 = L_in R_in reassemble the dense blocks
    # (the same floating-point products in aero.linear: equal to round-off)
    assert np.max(np.abs(g.A() - p.A1)) <= 1e-13 * np.max(np.abs(p.A1))
    assert np.max(np.abs(g.B() - p.B1)) <= 1e-13 * np.max(np.abs(p.B1))


def test_targeted_pairs_equal_dense_eig(wing):
    p = wing.full
    w2, modes = sla.eigh(p.Ks, p.Ms)
    ts = TargetedSolver(p, wing.wake_generator)
    for U in (120.0, 165.0):
        t = ts.solve(U, 1j * np.sqrt(w2), guesses=modes.astype(complex))
        pen = assemble(p, U)
        d = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 1.0)
        for j, lam in enumerate(t.eigenvalues):
            k = np.argmin(np.abs(d.eigenvalues - lam))
            # structural eigenvalues of a 332-state pencil: LAPACK ~1e-13, the structured
            # Newton converges to ~1e-15; 1e-9 as asked for the pairs
            assert abs(lam - d.eigenvalues[k]) <= 1e-9 * abs(lam)
            v, w = t.right[:, j], t.left[:, j]
            ph = np.vdot(v, d.right[:, k]) / abs(np.vdot(v, d.right[:, k]))  # Eq. (22) leaves a phase
            assert np.linalg.norm(v * ph - d.right[:, k]) <= 1e-9 * np.linalg.norm(d.right[:, k])
            assert np.linalg.norm(w * ph - d.left[:, k]) <= 1e-9 * np.linalg.norm(d.left[:, k])
        assert t.residuals.max() <= 1e-14


def test_flutter_speed_structured_equals_dense_wake(wing):
    p = wing.full
    speeds = np.linspace(100.0, 200.0, 11)
    s = flutter_analysis(p, speeds, method="targeted", generator=wing.wake_generator)
    ref = flutter_analysis(p, speeds, method="targeted")        # complex Schur form of the dense A1
    assert s.flutter_speed is not None and s.controlling_branch == ref.controlling_branch
    # both converge Newton on Re lam to xtol = 1e-13 on Schur complements equal to ~1e-14
    assert abs(s.flutter_speed - ref.flutter_speed) <= 1e-8 * ref.flutter_speed
    assert abs(s.flutter_frequency - ref.flutter_frequency) <= 1e-8 * ref.flutter_frequency
    # independent: at that speed the assembled pencil has the neutral eigenvalue (dense eig)
    lam = s.neutral[s.controlling_branch].eigenvalue
    pen = assemble(p, s.flutter_speed)
    d = eig_dense(pen.E, pen.L, select=lambda x: np.abs(x - lam) < 1.0)
    assert len(d) == 1 and abs(d.eigenvalues[0] - lam) <= 1e-9 * abs(lam)
    assert abs(d.eigenvalues[0].real) <= 1e-9 * abs(lam)


def test_fine_wake_flutter_never_forms_the_dense_pencil(monkeypatch):
    # Goland with a fine, long-rowed wake: 160 rows of c/200 (1/dx = 109 /m) on 2 x 2 panels,
    # n_w = 320. The moments C1 N^j L of the row transport N would reach ~1e325 unscaled (beyond
    # the double range): the structured path must keep its moment sums finite (stored for N / s)
    # instead of failing its Newton seeds and falling back to a dense eigen-solve of the pencil.
    import analyses.tracking as tracking

    card = load_card(CARD)
    grid = dataclasses.replace(card.grid, beam_elements=8, span_panels=2, chord_panels=2,
                               wake_rows=160, wake_spacing=0.005)
    wing = coupled_model(dataclasses.replace(card, grid=grid), reduce=False)
    g, p = wing.wake_generator, wing.full
    nil = g._nilpotent
    _, _, scale = g.projected(p.C1)._moments
    j = np.flatnonzero(scale > 0)
    assert g.shifted_nilpotent and g.n == p.n_w == 320
    assert np.all(np.isfinite(scale)) and np.max(np.log10(scale[j]) + j * np.log10(nil.scale)) > 309
    speeds = np.linspace(100.0, 200.0, 11)
    ref = flutter_analysis(p, speeds, method="targeted")        # complex Schur form of the dense A1

    def no_dense(*a, **k):
        raise AssertionError("the structured path must not assemble the pencil or solve it densely")

    monkeypatch.setattr(tracking, "eig_dense", no_dense)
    monkeypatch.setattr(tracking, "assemble", no_dense)
    s = flutter_analysis(p, speeds, method="targeted", generator=g)
    assert s.flutter_speed is not None and s.controlling_branch == ref.controlling_branch
    # both converge Newton on Re lam to xtol = 1e-13 on Schur complements equal to ~1e-14
    assert abs(s.flutter_speed - ref.flutter_speed) <= 1e-8 * ref.flutter_speed
    assert abs(s.flutter_frequency - ref.flutter_frequency) <= 1e-8 * ref.flutter_frequency
    assert s.tracked.max_residual() <= 1e-12
