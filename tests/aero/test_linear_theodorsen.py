"""Continuous-time linear UVLM (aero.linear, Eq. 75) against Theodorsen's 2-D theory.

Reference: aero.theory.theodorsen_section_loads (Theodorsen's C(k),
docs/references.md Sec. 3; Bisplinghoff, Ashley & Halfman Ch. 5).

Wing: flat rectangle, chord c = 0.3 m, full-span aspect ratio 40 from a
mirrored half wing, 8 spanwise strips stretched geometrically towards the tip
(0.66 c wide at the root: the mid-span section of the full wing is the root
strip, as in tests/aero/test_unsteady.py). U = 20 m/s, rho = 1.225 kg/m^3.
Wake: rows of one chordwise panel length (dx = dc, the shed row then has zero
length, aero.linear), N_w dx = 20 c long. Inputs are the control-point
normal-velocity perturbations u_n = n . (U - V) of Eq. (13), linearized:

* heave z = h e^{i w t}: V = i w h e_z, n = e_z, so u_n = -i w h;
* pitch alpha e^{i w t} nose-up about the quarter chord x_p: the normal
  tilts to (alpha, 0, 1) and V_z = -i w alpha (x - x_p), so
  u_n = U alpha + i w alpha (x_cp - x_p).

The output is the mid-span section lift, the root strip's normal force per
unit span (the unloaded reference has no lift, so the tilt of the normal does
not enter to first order).
"""
import functools

import numpy as np
import pytest

from aero.lattice import Surface, build_lattice
from aero.linear import WakeSettings, build_linear
from aero.theory import theodorsen_section_loads

CHORD, SPEED, RHO = 0.3, 20.0, 1.225
B = CHORD / 2.0
WAKE_CHORDS = 20.0


def _chart(semi_span, growth=2.5):
    def chart(u, v):
        u = np.asarray(u, dtype=float)
        v = np.asarray(v, dtype=float)
        y = semi_span * np.expm1(growth * v) / np.expm1(growth)
        return np.stack([u * CHORD, y, np.zeros_like(u)], axis=-1)

    return chart


@functools.lru_cache(maxsize=None)
def _model(nc, rows_per_panel=1.0):
    lat = build_lattice([Surface(_chart(20.0 * CHORD), nc, 8)], mirror=True)
    dx = CHORD / nc / rows_per_panel
    lin = build_linear(lat, WakeSettings(int(round(WAKE_CHORDS * CHORD / dx)), dx), density=RHO)
    return lat, lin


def _section_lift_ratio(lat, lin, ks, motion):
    """Mid-span lift over Theodorsen's, one complex ratio per reduced frequency."""
    root = lat.strip_of_panel == 0
    corners = lat.corners[0]
    width = np.linalg.norm(corners[0, 1] - corners[0, 0])
    amp = 1e-3
    out = []
    for k in ks:
        omega = k * SPEED / B
        if motion == "heave":
            u_n = np.full(lat.n_panels, -1j * omega * amp)
            ref, _ = theodorsen_section_loads(k, speed=SPEED, semichord=B, rho=RHO, heave=amp)
        else:
            u_n = SPEED * amp + 1j * omega * amp * (lat.collocation[:, 0] - CHORD / 4.0)
            ref, _ = theodorsen_section_loads(k, speed=SPEED, semichord=B, rho=RHO, pitch=amp, pitch_axis=-0.5)
        f = lin.frequency_response([omega], SPEED)[0] @ u_n
        lift = np.sum(f[root] * lat.normals[root, 2]) / width
        out.append(lift / complex(ref))
    return np.array(out)


# Chordwise panels per k: the error is first order in k dc / b (measured below); 8 panels
# (k dc / b <= 1/8 up to k = 0.5) and 16 at k = 1.
RESOLUTION = {8: (0.05, 0.1, 0.2, 0.5), 16: (1.0,)}


@pytest.mark.parametrize("motion", ["heave", "pitch"])
def test_section_lift_matches_theodorsen(motion):
    # Tolerance (brief): 5 % in magnitude, 5 deg in phase. Measured (heave; pitch within
    # 0.5 % / 0.7 deg of it): k = 0.05 +0.3 % / +0.7 deg (the 20 c wake), 0.1 -0.2 % / +0.5,
    # 0.2 +0.1 % / +1.1, 0.5 +1.8 % / +2.7 (8 panels), 1.0 +2.9 % / +1.6 (16 panels).
    # The former shed ring of length dx put these at +3 % / +5 deg (k = 0.1) and
    # +27 % / +12 deg (k = 0.5), well outside.
    for nc, ks in RESOLUTION.items():
        lat, lin = _model(nc)
        r = _section_lift_ratio(lat, lin, ks, motion)
        assert np.all(np.abs(np.abs(r) - 1.0) < 0.05), (nc, ks, np.abs(r))
        assert np.all(np.abs(np.degrees(np.angle(r))) < 5.0), (nc, ks, np.degrees(np.angle(r)))


def test_low_frequency_error_is_small():
    # Below k = 0.2 the 3-D lattice is within 0.5 % / 1.2 deg (measured, heave, 8 panels):
    # a tighter check that the shed-row placement, not only the trend, is right.
    lat, lin = _model(8)
    r = _section_lift_ratio(lat, lin, (0.05, 0.1, 0.2), "heave")
    assert np.all(np.abs(np.abs(r) - 1.0) < 0.005)
    assert np.all(np.abs(np.degrees(np.angle(r))) < 1.5)


def test_error_shrinks_with_chordwise_and_wake_refinement():
    # Panels and rows refined together (dx = dc), k = 0.5 and 1 heave: complex error
    # |L/L_T - 1| measured 0.097, 0.050, 0.026 (k = 0.5) and 0.153, 0.080, 0.041 (k = 1) for
    # 4, 8, 16 panels: first order, so each halving must at least cut it by 0.7.
    errs = []
    for nc in (4, 8, 16):
        lat, lin = _model(nc)
        errs.append(np.abs(_section_lift_ratio(lat, lin, (0.5, 1.0), "heave") - 1.0))
    errs = np.array(errs)
    assert np.all(errs[1] < 0.7 * errs[0]) and np.all(errs[2] < 0.7 * errs[1]), errs


def test_rows_shorter_or_longer_than_panels_stay_close():
    # The shed row ends a quarter row behind the trailing edge for any dx (aero.linear):
    # with 8 panels and rows of dc/2 or 2 dc the k = 0.2 lift stays within 1.5 % / 2 deg
    # (measured +1.2 % / +1.5 deg and -1.3 % / +1.2 deg; transported rows from the last ring
    # vertex row regardless of dx gave +3.1 % / +3.2 and -6.8 % / -2.9 deg).
    for rows_per_panel in (2.0, 0.5):
        lat, lin = _model(8, rows_per_panel)
        r = _section_lift_ratio(lat, lin, (0.2,), "heave")[0]
        assert abs(abs(r) - 1.0) < 0.015
        assert abs(np.degrees(np.angle(r))) < 2.0
