"""Neutral speeds (Eq. 31), envelope, L/H labels, V-g/V-f data (Eq. 32)."""
import numpy as np
import pytest

from _descriptor_models import random_primitives, section_hurwitz_flutter, section_primitives
from analyses.descriptor import assemble
from analyses.eigen import eig_dense
from analyses.errors import AnalysisInputError
from analyses.flutter import NeutralPoint, flutter_analysis, label_low_high, root_locus, vg_vf


@pytest.mark.parametrize("method", ["dense", "targeted"])
def test_typical_section_flutter_matches_hurwitz_quartic(method):
    # independent reference: hand-built quartic, Hurwitz minor Delta3(U) = 0 solved by numpy roots
    Uf, wf = section_hurwitz_flutter()
    r = flutter_analysis(section_primitives(), np.linspace(0.1, 4.0, 14), method=method)
    # Newton on Re lam with the analytic slope converges to rounding; the polynomial
    # root of the degree-6 Delta3 is good to ~1e-12: 1e-8 is the acceptance figure
    assert abs(r.flutter_speed - Uf) <= 1e-8 * Uf
    assert abs(r.flutter_frequency - wf) <= 1e-8 * wf
    assert r.controlling_branch is not None
    assert abs(r.neutral[r.controlling_branch].eigenvalue.real) <= 1e-12


def test_no_crossing_in_range_gives_none():
    Uf, _ = section_hurwitz_flutter()
    r = flutter_analysis(section_primitives(), np.linspace(0.1, 0.9 * Uf, 6))
    assert r.flutter_speed is None and r.controlling_branch is None and r.labels == {}


@pytest.mark.parametrize("method", ["dense", "targeted"])
def test_neutral_speeds_invariant_under_step_halving(method):
    p = random_primitives(1)
    grid = np.linspace(0.05, 4.0, 12)
    fine = np.linspace(0.05, 4.0, 23)   # halved step
    a, b = flutter_analysis(p, grid, method=method), flutter_analysis(p, fine, method=method)
    assert len(a.crossings) == len(b.crossings) >= 2
    for x, y in zip(a.crossings, b.crossings):
        assert x.branch == y.branch and x.direction == y.direction
        # acceptance 1e-6; root finding is converged to ~1e-13, the tracking is what is tested
        assert abs(x.speed - y.speed) <= 1e-6 * x.speed
    # each neutral speed is a true neutral eigenvalue of the pencil (independent dense solve)
    for x in a.crossings:
        pen = assemble(p, x.speed)
        lam = eig_dense(pen.E, pen.L).eigenvalues
        k = np.argmin(np.abs(lam - x.eigenvalue))
        assert abs(lam[k] - x.eigenvalue) <= 1e-10 and abs(lam[k].real) <= 1e-10


def test_envelope_controlling_branch_and_labels():
    p = random_primitives(1)
    r = flutter_analysis(p, np.linspace(0.05, 4.0, 16))
    speeds = {j: n.speed for j, n in r.neutral.items()}
    assert r.flutter_speed == min(speeds.values())
    assert r.controlling_branch == min(speeds, key=speeds.get)
    # rule: the two lowest neutral speeds, labelled by frequency at neutrality
    two = sorted(speeds, key=speeds.get)[:2]
    lo, hi = sorted(two, key=lambda j: r.neutral[j].frequency)
    assert r.labels == {"L": lo, "H": hi}


def _pt(branch, speed, freq):
    return NeutralPoint(branch, speed, freq, 1j * freq, np.zeros(1), np.zeros(1), 1 + 0j, 1)


def test_label_rule_is_by_frequency_not_by_speed_order():
    p = random_primitives(1)
    t = flutter_analysis(p, np.linspace(0.05, 1.0, 4)).tracked
    # branch 3 reaches neutrality first but at the higher frequency: it is H
    lab = label_low_high({3: _pt(3, 1.0, 5.0), 1: _pt(1, 2.0, 2.0), 0: _pt(0, 3.0, 1.0)}, t)
    assert lab == {"L": 1, "H": 3}
    # one neutral branch: partner is the tracked branch closest to neutrality
    j_close = max((j for j in range(t.n_branches) if j != 2), key=lambda j: t.eigenvalues[j].real.max())
    lab1 = label_low_high({2: _pt(2, 0.5, 100.0)}, t)
    assert lab1 == {"L": j_close, "H": 2}


def test_vg_vf_and_root_locus_data():
    p = random_primitives(1)
    r = flutter_analysis(p, np.linspace(0.05, 4.0, 12))
    d = vg_vf(r.tracked, omega0=2.0)
    lam = r.tracked.eigenvalues
    assert np.allclose(d.damping, lam.real / np.abs(lam.imag), rtol=1e-15)
    assert np.allclose(d.frequency, np.abs(lam.imag) / 2.0, rtol=1e-15)
    # g changes sign across the controlling neutral speed (Eq. 32 sign convention)
    j, Vf = r.controlling_branch, r.flutter_speed
    k = np.searchsorted(d.speeds, Vf)
    assert d.damping[j, k - 1] < 0 < d.damping[j, k]
    s, l = root_locus(r.tracked)
    assert np.array_equal(s, r.tracked.speeds) and np.array_equal(l, lam)
    with pytest.raises(AnalysisInputError, match="omega0"):
        vg_vf(r.tracked, omega0=-1.0)


def _torsion_divergence():
    # one torsion coordinate: lam^2 + 0.2 lam + (2 - 0.5 U^2) = 0; the pair coalesces on the
    # real axis at 2 - 0.5 U^2 = 0.01 (U = 1.99499) and diverges at U = 2 (analytic)
    from analyses.descriptor import Primitives
    return Primitives(A1=np.zeros((0, 0)), B1=np.zeros((0, 1)), C1=np.zeros((1, 0)),
                      D1=np.array([[0.5]]), Ddot1=np.zeros((1, 1)), Nq1=np.array([[1.0]]),
                      Nv=np.zeros((1, 1)), Ms=np.array([[1.0]]), Cs=np.array([[0.2]]),
                      Ks=np.array([[2.0]]))


@pytest.mark.parametrize("method", ["dense", "targeted"])
def test_divergence_is_not_flutter_and_branch_ends_at_coalescence(method):
    grid = np.linspace(0.1, 3.0, 15)
    r = flutter_analysis(_torsion_divergence(), grid, method=method)
    assert r.flutter_speed is None and r.crossings == ()
    assert r.divergence_speed == pytest.approx(2.0, rel=1e-14)
    # the branch ends past the coalescence speed, at the latest at the next grid speed
    # (the targeted path may end it earlier, at a halved step where Newton first failed)
    U_c = np.sqrt((2.0 - 0.01) / 0.5)
    assert U_c < r.tracked.ended[0] <= grid[np.searchsorted(grid, U_c)]
    assert np.all(np.isnan(r.tracked.eigenvalues[0, r.tracked.speeds >= r.tracked.ended[0]]))


def test_divergence_speeds_are_zero_eigenvalues_of_the_pencil():
    from analyses.flutter import divergence_speeds
    p = random_primitives(1, n_q=11, m=64, n_w=8)
    ud = divergence_speeds(p)
    assert ud.size >= 1
    for U in ud[:3]:
        pen = assemble(p, U)
        lam = eig_dense(pen.E, pen.L).eigenvalues
        # independent: a dense solve at U_D has a root at the origin (to eigenvalue accuracy)
        assert np.min(np.abs(lam)) <= 1e-9
