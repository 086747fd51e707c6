"""Branch tracking by biorthogonal overlap (never by frequency order) with the Eq. (79) gauge."""
import numpy as np
import pytest

from _descriptor_models import crossing_primitives, match_distance, random_primitives
from analyses.descriptor import assemble
from analyses.eigen import eig_dense
from analyses.errors import AnalysisInputError
from analyses.tracking import track_branches


@pytest.mark.parametrize("method", ["dense", "targeted"])
def test_tracking_follows_eigenvector_through_frequency_crossing(method):
    p = crossing_primitives()
    t = track_branches(p, np.linspace(0.2, 1.4, 13), method=method)
    assert t.n_branches == 2
    f = t.eigenvalues.imag
    hi = int(np.argmax(f[:, 0]))          # the branch seeded from mode 2 (omega ~ sqrt 2)
    lo = 1 - hi
    # content: mode 2's branch stays in coordinate 2 throughout (coupling 1e-3 mixes by
    # at most ~coupling / (frequency gap)^2 near the crossing, i.e. a few percent)
    q = t.right[:, :2, :]
    share2 = np.abs(q[:, 1, hi]) ** 2 / np.sum(np.abs(q[:, :, hi]) ** 2, axis=1)
    assert share2.min() > 0.9
    share1 = np.abs(q[:, 0, lo]) ** 2 / np.sum(np.abs(q[:, :, lo]) ** 2, axis=1)
    assert share1.min() > 0.9
    # frequency order really swapped, so frequency sorting would have exchanged the labels
    assert f[hi, 0] > f[lo, 0] and f[hi, -1] < f[lo, -1]
    # and mode 2 follows omega^2 = 2 - U^2 (coupling and damping shift it by < 1e-2)
    assert np.max(np.abs(f[hi] - np.sqrt(2 - t.speeds**2))) < 1e-2


@pytest.mark.parametrize("method", ["dense", "targeted"])
def test_sweep_residuals_and_eigenvalues(method):
    p = random_primitives(1)
    t = track_branches(p, np.linspace(0.05, 4.0, 25), method=method)
    # Eq. (22) along the whole sweep (acceptance: 1e-10 relative)
    assert t.max_residual() < 1e-10
    # and the unscaled ||W^H E V - I||_max of the pairs (dense: candidates near the branches)
    assert max(r.biorth_abs for r in t.residuals) < 1e-10
    assert t.n_branches == p.n_q  # one branch per structural mode, wake modes not seeded
    # every tracked eigenvalue is an eigenvalue of the pencil (independent dense solve)
    for k in (0, 12, t.speeds.size - 1):
        pen = assemble(p, t.speeds[k])
        lam = eig_dense(pen.E, pen.L).eigenvalues
        d = np.min(np.abs(t.eigenvalues[:, k][:, None] - lam[None, :]), axis=1)
        assert d.max() <= 1e-10
    # distinct branches at every speed (no two branches collapsed onto one eigenvalue)
    for k in range(t.speeds.size):
        lam = t.eigenvalues[:, k]
        gap = np.abs(lam[:, None] - lam[None, :]) + np.eye(lam.size)
        assert gap.min() > 1e-6


def test_dense_and_targeted_tracks_agree():
    p = random_primitives(1)
    grid = np.linspace(0.05, 4.0, 25)
    a, b = track_branches(p, grid, method="dense"), track_branches(p, grid, method="targeted")
    ka, kb = np.searchsorted(a.speeds, grid), np.searchsorted(b.speeds, grid)
    for k1, k2 in zip(ka, kb):
        assert match_distance(a.eigenvalues[:, k1], b.eigenvalues[:, k2]) <= 1e-9
    # branch identity agrees too: same seed order (by frequency at the first speed) -> same path
    assert np.max(np.abs(a.eigenvalues[:, ka] - b.eigenvalues[:, kb])) <= 1e-9


def test_strict_overlap_threshold_refines_without_changing_grid_values():
    p = random_primitives(1)
    grid = np.linspace(0.05, 4.0, 8)
    loose = track_branches(p, grid, overlap_min=0.5)
    strict = track_branches(p, grid, overlap_min=0.995)
    assert strict.speeds.size > loose.speeds.size           # halvings happened
    assert np.all(strict.overlaps[:, 1:].min(axis=0)[~strict.low_overlap[1:]] >= 0.995)
    k = np.searchsorted(strict.speeds, grid)
    assert np.allclose(strict.speeds[k], grid, rtol=0, atol=1e-15)
    assert np.max(np.abs(strict.eigenvalues[:, k] - loose.eigenvalues)) <= 1e-10


def test_bad_grids_raise():
    p = random_primitives(1)
    with pytest.raises(AnalysisInputError, match="strictly increasing"):
        track_branches(p, [1.0, 0.5])
    with pytest.raises(AnalysisInputError, match="overlap_min"):
        track_branches(p, [0.5, 1.0], overlap_min=1.5)


def test_failed_targeted_seed_on_a_large_pencil_fails_loudly(monkeypatch):
    # when Newton seeding fails, the dense fallback is allowed only up to DENSE_SEED_MAX_STATES:
    # above it the track stops with a one-line AnalysisFailure instead of a silent O(n^3) stall
    import analyses.tracking as tr
    from analyses.eigen import TargetedSolver
    from analyses.errors import AnalysisFailure

    p = random_primitives(seed=3)
    grid = np.linspace(0.5, 1.5, 5)
    reference = track_branches(p, grid, method="targeted")
    real_solve = TargetedSolver.solve
    calls = {"n": 0}

    def first_call_fails(self, *a, **k):   # the seeding solve fails, later steps work
        calls["n"] += 1
        if calls["n"] == 1:
            raise AnalysisInputError("two seeds converged to one eigenvalue")
        return real_solve(self, *a, **k)

    monkeypatch.setattr(TargetedSolver, "solve", first_call_fails)
    n = 2 * p.n_q + p.n_w
    monkeypatch.setattr(tr, "DENSE_SEED_MAX_STATES", n - 1)
    with pytest.raises(AnalysisFailure, match=f"{n}-state pencil"):
        track_branches(p, grid, method="targeted")
    # at the limit the dense spectrum seeds the track, which then equals the Newton-seeded one
    calls["n"] = 0
    monkeypatch.setattr(tr, "DENSE_SEED_MAX_STATES", n)
    fallback = track_branches(p, grid, method="targeted")
    assert match_distance(fallback.eigenvalues[:, -1], reference.eigenvalues[:, -1]) < 1e-8
