"""Goland wing flutter (docs/references.md Sec. 4) against SHARPy's linear UVLM.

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

from analyses.descriptor import assemble
from analyses.eigen import residuals
from analyses.participation import participation, state_groups
from zfold_mbs.card import load_card
from zfold_mbs.flutter.study import flutter_study, full_order_neutral

MODELS = Path(__file__).resolve().parents[3] / "models"
SHARPY_SPEED, SHARPY_FREQUENCY = 166.0, 69.3   # m/s, rad/s (docs/references.md Sec. 4)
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


def test_full_order_goland_tracking(study):
    # the whole sweep in full order (all 2560 wake states, targeted Schur-complement tracking with
    # the structured wake generator, a few seconds): same SHARPy band as the reduced study, within
    # 0.1 % of it (the r_w = 8 wake error at the crossing, 0.002 % measured), and the same neutral
    # point as the full-order Newton from the reduced one to 1e-8 (both solve the same full-order
    # Eq. 21 to round-off; 1e-8 allows for the neutral-refinement tolerances)
    full = flutter_study(load_card(MODELS / "goland.toml"), full_order=True)
    assert full.full_order and full.primitives.n_w == 2560
    assert full.flutter_speed == pytest.approx(SHARPY_SPEED, rel=SPEED_TOL)
    assert full.flutter_frequency == pytest.approx(SHARPY_FREQUENCY, rel=FREQ_TOL)
    assert full.flutter_speed == pytest.approx(study.flutter_speed, rel=1e-3)
    assert full.flutter_frequency == pytest.approx(study.flutter_frequency, rel=1e-3)
    U, w = full_order_neutral(study)
    assert full.flutter_speed == pytest.approx(U, rel=1e-8)
    assert full.flutter_frequency == pytest.approx(w, rel=1e-8)
    # Eq. (22) residuals (structured products, no assembled pencil) at round-off, as for the dense path
    assert full.residuals["max"] < 1e-10
    crit = full.branch(full.controlling_label)
    assert crit.ancestor == "T1.1" and crit.label == study.controlling_label
    # Eq. (33) participation at the neutral point (sparse E, no assembled pencil): the wake share of
    # the controlling pair is 0.045 in both orders, 7e-5 apart (measured; the reduced wake
    # coordinates are a Petrov-Galerkin projection of the full ones, Eq. 35, so the contraction
    # u_wake^H v_wake carries the reduction error); 5e-4 is ~1 % of the share
    red = study.branch(study.controlling_label)
    assert set(crit.participation) == set(red.participation) == {"B1", "wake"}
    assert crit.participation["wake"] == pytest.approx(red.participation["wake"], abs=5e-4)
    assert sum(crit.participation.values()) == pytest.approx(1.0, abs=1e-12)
    # independent check of the structured shares and residuals: one assembled dense pencil at the
    # neutral speed gives the same Eq. (33) shares (same contraction, summation order only: 1e-12)
    # and Eq. (22) backward errors of the neutral pair at round-off
    p = full.result.neutral[crit.branch]
    pen = assemble(full.primitives, p.speed)
    groups = state_groups(pen.blocks, full.primitives.partitions)
    dense = participation(pen.E, p.right, p.left, groups).as_dict()
    for g, share in dense.items():
        assert crit.participation[g] == pytest.approx(share, abs=1e-12)
    assert residuals(pen.E, pen.L, np.array([p.eigenvalue]), p.right[:, None], p.left[:, None]).max() < 1e-10


def test_readme_goland_row(study):
    # README results table, Goland row: "167.2 m/s, 69.5 rad/s" for the reduced and the full-order
    # wake (zfold reproduce, stage goland). Regression pin to the printed digits (half a unit of
    # the last one); the reference comparison (SHARPy, 3 %) is the test above.
    assert study.flutter_speed == pytest.approx(167.2, abs=0.05)
    assert study.flutter_frequency == pytest.approx(69.5, abs=0.05)
    U, w = full_order_neutral(study)
    assert U == pytest.approx(167.2, abs=0.05) and w == pytest.approx(69.5, abs=0.05)


def test_study_json_carries_its_crossing_resolution(study):
    # rows per shed wavelength 2 pi U / (omega dx_w) of the controlling crossing (Eq. 73 validity)
    from zfold_mbs.flutter.resolution import ROWS_PER_WAVELENGTH

    card = study.card
    rec = study.to_dict()["crossing_resolution"]
    ref = 2 * np.pi * study.flutter_speed / (study.flutter_frequency * card.grid.wake_spacing
                                              * card.components[0].chord)
    assert rec["controlling_rows_per_wavelength"] == pytest.approx(ref, rel=1e-12)
    assert rec["controlling_resolved"] is bool(ref >= ROWS_PER_WAVELENGTH)
    assert rec["unresolved_branches"] == [b.label for b in study.branches if b.status == "unresolved"]
