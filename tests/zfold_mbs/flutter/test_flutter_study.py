"""Flutter study on the Z-fold baseline card (reduced wake): invariants, not paper numbers.

The baseline structure is a first guess (docs/calibration.md calibrates it), so these tests
assert properties that hold for any card: Eq. (22) residuals, invariance of the
neutral speeds under step halving, Eq. (37) and branch tangents against central
differences, share sums, hinge dominance of a soft-hinge mode, and the full-order
(structured-wake) study against the dense Schur-form reference.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from analyses.descriptor import assemble, project_wake
from analyses.eigen import eig_dense
from analyses.sensitivity import dlambda_dprimitive
from zfold_mbs.card import load_card
from zfold_mbs.coupling.primitives import coupled_model
from zfold_mbs.errors import InputError
from zfold_mbs.flutter.study import flutter_study, primitive_derivatives

MODELS = Path(__file__).resolve().parents[3] / "models"
CARD = MODELS / "zfold_baseline.toml"
FOLD = 30.0


@pytest.fixture(scope="module")
def card():
    return load_card(CARD).with_configuration(fold_deg=FOLD)


@pytest.fixture(scope="module")
def coupled(card):
    return coupled_model(card, reduce=True)


@pytest.fixture(scope="module")
def study(card, coupled):
    return flutter_study(card, coupled=coupled, tangents=True)


def _shifted(coupled, **conf):
    """Reduced model at a shifted configuration, projected with the centre wake basis."""
    card = coupled.card.with_configuration(**conf)
    cm = coupled_model(card, reduce=False)
    red = project_wake(cm.full, coupled.wake_basis.V, coupled.wake_basis.W)
    return card, dataclasses.replace(cm, reduced=red, wake_basis=coupled.wake_basis)


def test_residuals_and_step_halving(card, coupled, study):
    # Eq. (22) residuals are backward errors of dense LAPACK solves: round-off level (< 1e-10 demanded)
    assert study.residuals["max"] < 1e-10
    assert study.flutter_speed is not None and len(study.result.neutral) >= 2
    f = card.flutter
    fine = flutter_study(card, coupled=coupled, speeds=np.linspace(f.speed_min, f.speed_max, 2 * f.speed_count - 1))
    # the neutral speeds are roots refined by Newton to 1e-13 U; the grid only brackets them,
    # so halving the step must leave every one unchanged (1e-6 relative demanded)
    coarse = {b.label: b.neutral_speed for b in study.branches if b.neutral_speed is not None}
    halved = {b.label: b.neutral_speed for b in fine.branches if b.neutral_speed is not None}
    assert coarse.keys() == halved.keys()
    for k in coarse:
        assert halved[k] == pytest.approx(coarse[k], rel=1e-6)
    assert fine.residuals["max"] < 1e-10


def test_shares_sum_to_one(study):
    for b in study.branches:
        assert sum(b.participation.values()) == pytest.approx(1.0, abs=1e-12)
        assert sum(b.energy.values()) == pytest.approx(1.0, abs=1e-12)
        assert set(b.participation) == {"B1", "B2", "B3", "J12", "J23", "wake"}
        assert set(b.energy) == {"B1", "B2", "B3", "J12", "J23"}


def test_vstar_and_frequency_ratio(card, study):
    # nomenclature: V* = U / (b omega0), b = c / 2, omega0 = 2 pi f0 (card [model])
    b, w0 = card.components[0].chord / 2, 2 * np.pi * card.model.reference_frequency_hz
    assert study.flutter_speed_vstar == pytest.approx(study.flutter_speed / (b * w0), rel=1e-14)
    assert study.flutter_frequency_ratio == pytest.approx(study.flutter_frequency / w0, rel=1e-14)


def test_eigenvalue_derivative_offset_matches_central_difference(coupled):
    # Eq. (37) with dP/d eps_A against central differences of the eigenvalues themselves, at a
    # fixed speed, both from the same rebuilt primitive sets (fixed wake basis). The primitives
    # are affine in eps_A (lever arms), so the only FD error is O(h^2) of lambda(eps), ~1e-7 at h = 1e-4 (1e-5 at h = 1e-3,
    # measured), round-off ~1e-15 |lam| / h: 1e-5 relative is safe.
    U, h = 3.0, 1e-4
    prims = coupled.reduced
    dP = primitive_derivatives(coupled, "offset", step=h)
    pen = assemble(prims, U)
    res = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 1.0)
    eps0 = coupled.card.configuration.offset
    lam_pm = []
    for e in (eps0 + h, eps0 - h):
        _, cm = _shifted(coupled, offset=e)
        p = assemble(cm.reduced, U)
        lam_pm.append(eig_dense(p.E, p.L).eigenvalues)
    checked = 0
    for j, lam in enumerate(res.eigenvalues):
        if abs(lam) > 200.0:
            continue  # the fast in-plane / hinge roots barely move: relative FD noise dominates
        lp = lam_pm[0][np.argmin(np.abs(lam_pm[0] - lam))]
        lm = lam_pm[1][np.argmin(np.abs(lam_pm[1] - lam))]
        fd = (lp - lm) / (2 * h)
        an = dlambda_dprimitive(prims, U, lam, res.right[:, j], res.left[:, j], dP)
        assert abs(an - fd) <= 1e-5 * abs(fd), (lam, an, fd)
        checked += 1
    assert checked >= 5


@pytest.mark.parametrize("parameter, step", [("offset", 1e-4), ("fold", np.radians(0.005))])
def test_branch_tangents_match_central_difference(coupled, study, parameter, step):
    # dV_j0/dmu (equation after Eq. 31) against central differences of the Newton-refined neutral
    # speeds at mu +/- h (same fixed wake basis). Truncation O(h^2): measured 2.8e-5 relative at
    # h = 1e-3, so ~3e-7 at h = 1e-4; Newton tolerance 1e-13 U / h ~ 1e-9: 1e-5 relative is safe.
    conf = coupled.card.configuration
    key, x0, to_card = (("offset", conf.offset, float) if parameter == "offset"
                        else ("fold_deg", conf.fold, np.degrees))
    for b in study.branches:
        if b.neutral_speed is None:
            continue
        V0 = b.neutral_speed
        speeds = np.linspace(0.9 * V0, 1.1 * V0, 5)
        vals = []
        for x in (x0 + step, x0 - step):
            card, cm = _shifted(coupled, **{key: to_card(x)})
            st = flutter_study(card, coupled=cm, speeds=speeds)
            vals.append(next(s.neutral_speed for s in st.branches if s.ancestor == b.ancestor))
        fd = (vals[0] - vals[1]) / (2 * step)
        an = b.tangent_offset if parameter == "offset" else b.tangent_fold
        assert an == pytest.approx(fd, rel=1e-5)


def test_soft_hinge_mode_is_dominated_by_its_hinge():
    # Hinge springs 1e-2 N m/rad against beam bending stiffness EI/L ~ 3.5 N m: the lowest two
    # modes are rigid flapping about the hinges, so their strain energy is almost all in the
    # springs (beam share ~ k_h / (EI/L) ~ 3e-3). At 0.01-0.03 m/s the aerodynamic stiffness
    # (~ q c L ~ 1e-5 N m/rad) is far below the springs, so the modes stay structural and so is
    # their left-right participation. Each flapping mode also turns the other hinge a little
    # (9 % of its energy, measured) and bends the beams by 1.1 % (measured), so the own hinge must
    # hold > 0.8 and the two together > 0.97.
    card = load_card(CARD).with_configuration(fold_deg=FOLD).with_hinge_stiffness(1e-2)
    card = dataclasses.replace(card, flutter=dataclasses.replace(card.flutter, speed_min=0.01, speed_max=0.03,
                                                                 speed_count=3))
    st = flutter_study(card)
    hinge_branches = [b for b in st.branches if b.ancestor.startswith("theta")]
    assert sorted(b.ancestor for b in hinge_branches[:2]) == ["theta12", "theta23"]
    for b in hinge_branches:
        hinge = "J" + b.ancestor[len("theta"):]
        assert b.energy[hinge] > 0.8 and b.energy["J12"] + b.energy["J23"] > 0.97
        assert max(b.participation, key=b.participation.get) == hinge
        assert b.participation[hinge] > 0.8
    # the stiff-hinge baseline: no hinge-dominated mode among the lowest branches
    base = load_card(CARD).with_configuration(fold_deg=FOLD)
    assert all(v < 0.05 for b in flutter_study(base).branches[:4] for k, v in b.energy.items() if k.startswith("J"))


def test_fold_without_hinges_is_rejected():
    card = load_card(MODELS / "goland.toml")
    bad = dataclasses.replace(card, configuration=dataclasses.replace(card.configuration, fold_deg=10.0))
    with pytest.raises(InputError, match="fold_deg"):
        flutter_study(bad, full_order=True)


def test_full_order_study_matches_the_dense_schur_path(card):
    # Full-order wake (576 states at the baseline grid) on the structured path (no assembled pencil)
    # against an independent computation: the same sweep with the dense Schur form of A1
    # (analyses.flutter.flutter_analysis, method 'targeted' without generator) and the Eq. (33)
    # shares of its neutral pairs from the assembled E. Both solve the same Eq. (21) to round-off
    # and refine the neutral speeds to 1e-13 U, so 1e-9 relative is safe (2e-15 measured); the
    # shares are normalized contractions of the same pairs: 1e-9 absolute (3e-15 measured).
    from analyses.flutter import flutter_analysis
    from analyses.participation import participation, state_groups

    # a short sweep over the two crossings (5.0 and 5.3 m/s at 30 deg, full order) keeps the dense
    # reference cheap; both paths seed from the same undamped modes, so branch indices agree
    cm = coupled_model(card, reduce=False)
    speeds = np.linspace(4.0, 6.5, 11)
    full = flutter_study(card, coupled=cm, full_order=True, speeds=speeds)
    assert full.residuals["max"] < 1e-10
    ref = flutter_analysis(cm.full, speeds, method="targeted")
    crossing = [b for b in full.branches if b.status == "crossing"]
    assert len(crossing) >= 2
    for b in crossing:
        p = ref.neutral[b.branch]
        assert b.neutral_speed == pytest.approx(p.speed, rel=1e-9)
        assert b.neutral_frequency == pytest.approx(abs(p.frequency), rel=1e-9)
        pen = assemble(cm.full, p.speed)
        dense = participation(pen.E, p.right, p.left, state_groups(pen.blocks, cm.full.partitions)).as_dict()
        assert dense.keys() == b.participation.keys()
        for g, share in dense.items():
            assert b.participation[g] == pytest.approx(share, abs=1e-9)
    assert full.flutter_speed == pytest.approx(ref.flutter_speed, rel=1e-9)
