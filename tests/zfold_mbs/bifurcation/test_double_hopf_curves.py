"""Simultaneous-neutrality curves (paper Eq. 38, Fig. 13a) pass through the flutter map's switches.

Reference: the L->H switch of the controlling branch located by ``zfold flutter-map``'s own
machinery (continued labels, bracketing search on V_L0* - V_H0* to 0.01 deg), an independent
computation from per-configuration speed sweeps; the curve comes from continuation on a
local chart seeded away from the switch's offset.
"""
import math

import numpy as np
import pytest

from zfold_mbs.bifurcation.curves import neutrality_curve, split_low_high
from zfold_mbs.bifurcation.seeds import labelled_neutral, slice_switches
from zfold_mbs.card import load_card
from zfold_mbs.studies.flutter_map import MapGrid, flutter_map

CARD = "models/zfold_baseline.toml"


@pytest.fixture(scope="module")
def card():
    return load_card(CARD)


@pytest.fixture(scope="module")
def map_switch(card):
    fmap = flutter_map(card, MapGrid((-0.25,), (10.0, 15.0)), switch_tol_deg=0.01)
    (sw,) = [s for s in fmap.switches if s.from_ == "L" and s.to == "H"]
    return sw


def test_high_curve_through_map_switch(card, map_switch):
    """One chart box around (-0.27, 14.8 deg): the curve's fold at eps_A = -0.25 matches the map's
    located switch to its bracket (0.01 deg) plus the chart error (~1e-3 deg); tolerance 0.02 deg.
    Both branches are neutral there at the same V*, which the map brackets: V* within 1e-3."""
    e0, f0 = -0.27, 14.8
    got = labelled_neutral(card, e0, f0)
    ref = {b: got[b][1] for b in ("L", "H")}
    x0 = np.array([e0, math.radians(f0), got["H"][0]])
    curve = neutrality_curve(card, x0, ref, max_boxes=1)
    (x,) = curve.at_offset(-0.25)
    assert math.degrees(x[1]) == pytest.approx(map_switch.fold_deg, abs=0.02)
    assert map_switch.fold_lo - 0.01 <= math.degrees(x[1]) <= map_switch.fold_hi + 0.01
    vh = map_switch.speeds_lo["H"] if map_switch.speeds_lo["H"] is not None else map_switch.speeds_hi["H"]
    assert x[2] == pytest.approx(vh, abs=1e-3)


def test_seeds_bracket_switches(card):
    """The slice seeds (linear interpolation of V_L0* - V_H0* on a 5-deg grid) find one H->L and one
    L->H switch on the -0.25 slice around the valley (the map: H at 5, L at 10, H at 15 deg)."""
    seeds = slice_switches(card, -0.25, [5.0, 10.0, 15.0])
    kinds = [s.kind for s in seeds]
    assert kinds == ["H->L", "L->H"]
    assert 5.0 < math.degrees(seeds[0].fold) < 10.0 < math.degrees(seeds[1].fold) < 15.0


def test_split_low_high_turning_point():
    """split_low_high cuts a curve at its largest offset: a parabola eps = -(phi - 10)^2 traced from
    low to high fold splits at phi = 10 into two halves ordered by offset."""
    from zfold_mbs.bifurcation.curves import CurvePoint, NeutralityCurve

    phis = np.linspace(6.0, 14.0, 9)
    pts = tuple(CurvePoint(np.array([-0.2 - 0.002 * (p - 10.0) ** 2, math.radians(p), 2.0]),
                           {"L": 1j, "H": 2j}, 0, 1.0) for p in phis)
    low, high = split_low_high(NeutralityCurve("c", pts, ()))
    assert [math.degrees(p.x[1]) for p in low.points] == pytest.approx([6, 7, 8, 9, 10])
    assert [math.degrees(p.x[1]) for p in high.points] == pytest.approx([14, 13, 12, 11, 10])


def test_split_without_turning_point_follows_seed_kind():
    """A monotone curve (no interior offset maximum) is the locus of its seed's switch."""
    from zfold_mbs.bifurcation.curves import CurvePoint, NeutralityCurve

    pts = tuple(CurvePoint(np.array([e, math.radians(6.0 + e), 2.0]), {"L": 1j, "H": 2j}, 0, 1.0)
                for e in (-0.2, -0.3, -0.35))
    low, high = split_low_high(NeutralityCurve("c", pts, ()), "H->L")
    assert high.points == () and [p.x[0] for p in low.points] == [-0.35, -0.3, -0.2]
    low, high = split_low_high(NeutralityCurve("c", pts, ()), "L->H")
    assert low.points == () and len(high.points) == 3
