"""Verification study (paper Sec. III, Eq. 24-29): the quick subset and the Eq. (29) error.

One quick run (VerificationPlan.quick(): reference N_e = 8, L_w/c = 4.8,
dx_w/c = 0.30; about 10 s) is shared by the tests of this module.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.studies.verification import (
    SpatialGrid,
    VerificationPlan,
    error_pct,
    generalized_transfer,
    port_weights,
    reduced_coupled,
    run_verification,
)

CARD = Path(__file__).resolve().parents[3] / "models" / "zfold_baseline.toml"


@pytest.fixture(scope="module")
def quick():
    return run_verification(load_card(CARD), VerificationPlan.quick())


def test_spatial_errors_decrease_toward_the_reference(quick):
    # Each sequence refines one parameter toward the common reference; the paper (Sec. III B)
    # reports monotone speed errors for the structural and wake-length sequences, and on this
    # coarse subset the wake-spacing sequence is in its asymptotic range too.
    for seq in ("structure", "wake_length", "wake_spacing"):
        es = quick.sequence(seq)
        e_v = [e.e_speed for e in es]
        assert e_v[-1] == 0.0  # the last entry is the reference grid itself
        assert all(a > b for a, b in zip(e_v, e_v[1:])), (seq, e_v)
    e_w = [e.e_frequency for e in quick.sequence("wake_length")]
    assert all(a > b for a, b in zip(e_w, e_w[1:])), e_w


def test_reduced_and_full_order_wake_agree(quick):
    # Every spatial value is a full-order-wake neutral point; the balanced r_w = 24 model it was
    # refined from must agree with it (Hankel tail of that order: 1e-5 relative in speed).
    for e in quick.spatial:
        assert e.value.full_order
        assert abs(e.value.reduced_vstar - e.value.vstar) <= 1e-4 * e.value.vstar
        assert abs(e.value.reduced_frequency_ratio - e.value.frequency_ratio) <= 1e-4 * e.value.frequency_ratio


def test_rom_errors_vanish_at_the_reference_and_frf_error_falls_with_rw(quick):
    rs_ref, rw_ref = quick.plan.rom_reference
    for e in quick.rom:
        if (e.r_s, e.r_w) == (rs_ref, rw_ref):
            assert e.e_speed == 0.0 and e.e_frequency == 0.0 and e.e_frf == 0.0
    wake = {e.r_w: e.e_frf for e in quick.rom_sequence("P1", "wake")}
    # balanced truncation: more retained Hankel directions, smaller transfer error overall
    # (not strictly monotone, Sec. III C); the order-3 model must be clearly worse than order 7
    assert wake[3] > wake[6] > wake[7] > 0.0, wake
    assert wake[7] < 0.25 * wake[3]


def test_error_definition_eq25():
    assert error_pct(1.01, 1.0) == pytest.approx(1.0, rel=1e-12)
    assert error_pct(0.98, -1.0) == pytest.approx(198.0, rel=1e-12)


def test_frf_error_equals_a_dense_computation():
    # Eq. (29) of a reduced wake against the full-order wake, recomputed here with dense
    # resolvent solves and an explicit trapezoidal sum in ln k: agreement to round-off.
    from aero.reduction import frequency_grid, frf_error
    from zfold_mbs.coupling.primitives import coupled_model

    card = load_card(CARD).with_configuration(offset=-0.20, fold_deg=30.0)
    cm = coupled_model(card, reduce=False)
    red = reduced_coupled(cm, 4).reduced
    U = 4.0
    fg = frequency_grid(cm.semichord, U, count=12)
    w = port_weights(cm.structure.M_s)
    ours = frf_error(generalized_transfer(cm.full, U, fg.omega, w),
                     generalized_transfer(red, U, fg.omega, w), fg.weights)

    def dense(p):
        out = []
        for om in fg.omega:
            s = 1j * om
            wake = np.linalg.solve(s * np.eye(p.n_w) - U * p.A1, U * p.B1)
            Ga = U * p.C1 @ wake + U * p.D1 + s * p.Ddot1
            out.append(np.diag(w) @ Ga @ (U * p.Nq1 + s * p.Nv) @ np.diag(w))
        return np.array(out)

    Gf, Gr = dense(cm.full), dense(red)
    k = fg.k
    h = np.log(k[-1] / k[0]) / (k.size - 1)
    wt = np.full(k.size, h)
    wt[[0, -1]] = h / 2
    num = np.sum(wt * np.sum(np.abs(Gr - Gf) ** 2, axis=(1, 2)))
    den = np.sum(wt * np.sum(np.abs(Gf) ** 2, axis=(1, 2)))
    assert ours == pytest.approx(100 * np.sqrt(num / den), rel=1e-8)
    assert 0.0 < ours < 5.0  # a 4-state balanced wake is a few tenths of a percent (Table 3)


def test_table3_rows_come_from_the_sequences(quick):
    rows = {r["comparison"].split(",")[0]: r for r in quick.table3()}
    wl = rows["Wake length"]
    assert wl["ours"] is None  # L_w/c = 7.2 is not in the quick subset
    rom = rows["Baseline wake ROM"]["ours"]
    e4 = [e for e in quick.rom if e.sequence == "wake" and e.r_w == quick.baseline_wake_order]
    assert rom["speed"] == (min(e.e_speed for e in e4), max(e.e_speed for e in e4))


def test_written_files_hold_the_numbers(quick, tmp_path):
    from zfold_mbs.studies.verification_report import write_verification

    paths = write_verification(quick, tmp_path)
    names = {p.name for p in paths}
    assert {"verification.json", "verification.md", "fig3_structure.png", "fig7_wake_rom.png"} <= names
    doc = json.loads((tmp_path / "verification.json").read_text())
    assert doc["reference"]["vstar"] == pytest.approx(quick.reference.vstar, rel=1e-15)
    spat = [d["e_speed_pct"] for d in doc["spatial"]]
    assert spat == pytest.approx([e.e_speed for e in quick.spatial], rel=1e-15)
    assert doc["quick"] is True
    assert not list(tmp_path.glob(".*.tmp*"))  # atomic writes leave no temporaries


def test_bad_plans_and_grids_raise():
    with pytest.raises(InputError, match="reference"):
        VerificationPlan(elements=(4, 6))
    with pytest.raises(InputError, match="rom_reference"):
        VerificationPlan(structural_orders=(3, 4))
    assert SpatialGrid(16, 64, 0.15).wake_length == pytest.approx(9.6)
    g = SpatialGrid(6, 10, 0.3).apply(load_card(CARD))
    assert (g.grid.beam_elements, g.grid.span_panels, g.grid.wake_rows) == (6, 6, 10)
    paper = VerificationPlan.paper()
    assert paper.wake_rows_spacing == (32, 36, 40, 46, 53, 64) and paper.is_quick is False
    # the paper's spacings (Sec. III B) from whole row counts over L_w/c = 9.6
    dx = [p for p, _ in paper.spatial_grids()["wake_spacing"]]
    assert dx == pytest.approx([0.3000, 0.2667, 0.2400, 0.2087, 0.1811, 0.1500], abs=5e-5)
    assert [g.wake_rows for _, g in paper.spatial_grids()["wake_length"]] == list(range(48, 65, 2))


def test_reference_without_crossing_is_an_input_error():
    # the baseline flutter speed is above 4 m/s on every grid (Table 3 reference V* ~ 2, b omega0 = 2.5 m/s):
    # a speed range ending at 2 m/s has no crossing, and the common reference cannot be missing
    from zfold_mbs.studies.verification import NoCrossing

    card = load_card(CARD)
    card = dataclasses.replace(card, flutter=dataclasses.replace(card.flutter, speed_max=2.0, speed_count=5))
    with pytest.raises(NoCrossing, match="no crossing"):
        run_verification(card, VerificationPlan.quick())


def test_rom_sequence_uses_the_projects_reduced_model():
    # The wake sequence balances once and truncates at every order; at the card's r_w it must be
    # the very model zfold_mbs.coupling.primitives builds for every other study (same ports, same gauge).
    from zfold_mbs.coupling.primitives import coupled_model

    card = load_card(CARD).with_configuration(offset=-0.35, fold_deg=60.0)
    ref = coupled_model(card)
    ours = reduced_coupled(coupled_model(card, reduce=False, structure=ref.structure), card.reduction.wake_order)
    for name in ("A1", "B1", "C1"):
        a, b = getattr(ref.reduced, name), getattr(ours.reduced, name)
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a))  # identical up to round-off
