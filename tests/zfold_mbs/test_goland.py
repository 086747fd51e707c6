"""Goland wing flutter (REFERENCE-VALUES.md Sec. 4) against SHARPy's linear UVLM.

Like-for-like reference: SHARPy, 16 x 16 panels per side, mirrored, wake 10
chords, 4 structural modes: 166 m/s (within 1 %), about 69.3 rad/s. The card
(models/goland.toml) uses the same lattice and wake.

Tolerance: the issue's 3 % for both. We measure 167.17 m/s (+0.7 %) and
69.51 rad/s (+0.3 %), reduced (r_w = 8) and full order alike; the grid and
order convergence and the history of the number (171.2 m/s before the
near-wake placement of aero.linear was corrected) are in docs/flutter.md.
"""
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.flutter_study import flutter_study, full_order_neutral

MODELS = Path(__file__).resolve().parents[2] / "models"
SHARPY_SPEED, SHARPY_FREQUENCY = 166.0, 69.3   # m/s, rad/s (REFERENCE-VALUES Sec. 4)
SPEED_TOL, FREQ_TOL = 0.03, 0.03               # module docstring


@pytest.fixture(scope="module")
def study():
    return flutter_study(load_card(MODELS / "goland.toml"))


def test_reduced_goland_flutter_speed_and_frequency(study):
    assert study.flutter_speed == pytest.approx(SHARPY_SPEED, rel=SPEED_TOL)
    assert study.flutter_frequency == pytest.approx(SHARPY_FREQUENCY, rel=FREQ_TOL)
    # bending-torsion flutter: the critical root descends from first torsion and its frequency
    # lies between the in-vacuo first bending and first torsion frequencies (coalescence)
    crit = study.branch(study.controlling_label)
    assert crit.ancestor == "T1.1"
    f_hz = study.coupled.structure.frequencies_hz
    w_b, w_t = 2 * np.pi * f_hz[0], 2 * np.pi * f_hz[1]
    assert w_b < study.flutter_frequency < w_t
    assert study.residuals["max"] < 1e-10


def test_full_order_neutral_point_validates_the_reduced_wake(study):
    # the reduced neutral point recomputed with all 2560 wake states (sparse-plus-low-rank
    # resolvent): same reference band, and the r_w = 8 wake error at the crossing is 0.002 %
    # (measured; 0.04 % before the aero.linear near-wake revision), so 0.1 % is the bound asserted
    U, w = full_order_neutral(study)
    assert U == pytest.approx(SHARPY_SPEED, rel=SPEED_TOL)
    assert w == pytest.approx(SHARPY_FREQUENCY, rel=FREQ_TOL)
    assert U == pytest.approx(study.flutter_speed, rel=1e-3)
    assert w == pytest.approx(study.flutter_frequency, rel=1e-3)


def test_in_plane_vectors_are_aerodynamically_inert(study):
    # flat wing at zero incidence: in-plane motion is tangent to the surface, so it produces no
    # normal wash (Eq. 13: N_q1 and N_v vanish on IP columns, analytically; the IP vectors are
    # numerical eigenvectors whose out-of-plane content is at the eigen-solver accuracy, 6e-9
    # measured, hence 1e-7) and, with zero structural damping, their branches keep Re lam at
    # round-off: 'inert', never a crossing
    p = study.primitives
    ip = [i for i, lab in enumerate(study.coupled.structure.labels) if lab.startswith("IP")]
    assert np.abs(p.Nq1[:, ip]).max() <= 1e-7 * np.abs(p.Nq1).max()
    assert np.abs(p.Nv[:, ip]).max() <= 1e-7 * np.abs(p.Nv).max()
    inert = [b for b in study.branches if b.status == "inert"]
    assert sorted(b.ancestor for b in inert) == ["IP1.1", "IP1.2"]
    for b in inert:
        lam = study.result.tracked.eigenvalues[b.branch]
        assert np.max(np.abs(lam.real) / np.abs(lam)) < 1e-12


@pytest.mark.slow
def test_full_order_goland_tracking():
    # the whole sweep in full order (targeted Schur-complement tracking, several minutes):
    # same neutral point as the sparse full-order Newton to 1e-8 (both solve the same
    # full-order Eq. 21 to round-off; 1e-8 allows for the neutral-refinement tolerances)
    card = load_card(MODELS / "goland.toml")
    full = flutter_study(card, full_order=True)
    assert full.flutter_speed == pytest.approx(SHARPY_SPEED, rel=SPEED_TOL)
    assert full.flutter_frequency == pytest.approx(SHARPY_FREQUENCY, rel=FREQ_TOL)
    U, w = full_order_neutral(flutter_study(card))
    assert full.flutter_speed == pytest.approx(U, rel=1e-8)
    assert full.flutter_frequency == pytest.approx(w, rel=1e-8)
