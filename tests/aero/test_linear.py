"""Linear UVLM realization (Eq. 19, 72-75) against the steady solve and an
independent un-eliminated assembly at an explicit speed."""
import numpy as np
import pytest

from aero.errors import AeroInputError
from aero.influence import bound_influence, wake_influence
from aero.lattice import Surface, build_lattice, flat_chart
from aero.linear import WakeSettings, build_linear
from aero.steady import solve_steady

C, L = 0.18, 0.75


def _folded(mirror=True, nu=3, nv=4, phi=np.deg2rad(25.0)):
    # two components, the second folded up by phi about the chordwise joint axis
    tip = np.array([0.0, L, 0.0])
    s1 = Surface(flat_chart([0, 0, 0], tip, C), nu, nv)
    s2 = Surface(flat_chart(tip, [0, L * np.cos(phi), L * np.sin(phi)], C), nu, nv)
    return build_lattice([s1, s2], mirror=mirror)


def _rect(mirror, nu=3, nv_half=4):
    if mirror:
        return build_lattice([Surface(flat_chart([0, 0, 0], [0, L, 0], C), nu, nv_half)], mirror=True)
    return build_lattice([Surface(flat_chart([0, -L, 0], [0, 2 * L, 0], C), nu, 2 * nv_half)])


@pytest.mark.parametrize("make", [lambda: _rect(True), lambda: _folded(True), lambda: _folded(False)])
def test_zero_frequency_gain_equals_steady_solve(make):
    # At s = 0 every wake row carries the trailing-edge circulation (Eq. 73 at rest): with the
    # shed row (last ring vertex row -> dx/4 behind the TE) one closed flat strip of length
    # N_w dx + (dx - dc)/4 behind the last ring vertex row (transported length L_w = N_w dx,
    # Table 2, aero.linear). The steady solve with that closed wake is the
    # like-for-like reference. Its KJ loads use U_inf = U (cos a, 0, sin a) on the same bound
    # segments, so its normal force is exactly cos(a) times the linear one (the e_z x dl part
    # has no normal component for surfaces folded about x). Both are linear solves with
    # condition numbers ~1e2: agreement to rounding, 1e-8.
    lat = make()
    wake = WakeSettings.from_chords(12, 0.3, C)
    lin = build_linear(lat, wake, density=1.1)
    U, a = 9.0, np.deg2rad(2.0)
    u_n = lat.normals @ (U * np.array([np.cos(a), 0.0, np.sin(a)]))  # Eq. (13), rigid, v_A = 0
    f_lin = lin.static_gain(U) @ u_n
    dc = C / lat.shapes[0][0]
    length = wake.n_rows * wake.row_length + (wake.row_length - dc) / 4
    st = solve_steady(lat, a, speed=U, density=1.1, wake_length=length)
    np.testing.assert_allclose(st.panel_normal_force / np.cos(a), f_lin, rtol=1e-8, atol=1e-8 * np.abs(f_lin).max())
    # and the FRF at omega = 0 is the same gain
    np.testing.assert_allclose(lin.frequency_response([0.0], U)[0].real, lin.static_gain(U), rtol=1e-9,
                               atol=1e-10 * np.abs(lin.static_gain(U)).max())


def test_mirrored_half_equals_explicit_full_span():
    # images add influence only: for a symmetric input the full-span response on the right half
    # equals the half model, at zero and at finite frequency; rounding only (1e-10)
    wake = WakeSettings.from_chords(10, 0.3, C)
    half = build_linear(_rect(True), wake)
    full = build_linear(_rect(False), wake)
    idx = np.arange(24).reshape(3, 8)
    right, left = idx[:, 4:].ravel(), idx[:, 3::-1].ravel()
    U = 5.0
    Gh = half.frequency_response([0.0, 20.0], U)
    Gf = full.frequency_response([0.0, 20.0], U)
    Gf_sym = Gf[:, right][:, :, right] + Gf[:, right][:, :, left]
    np.testing.assert_allclose(Gh, Gf_sym, rtol=1e-10, atol=1e-10 * np.abs(Gh).max())
    np.testing.assert_allclose(half.static_gain(U), Gf_sym[0].real, rtol=1e-10, atol=1e-10 * np.abs(Gh).max())


def _independent_frf(lat, lin, wake, U, rho, omegas):
    """Un-eliminated Eq. (14) + Eq. (74) at explicit speed U: [Gamma_b, Gamma_w0, Gamma_w].

    Influences assembled here from aero.influence: bound rings; the shed ring from the last
    ring vertex row to dx/4 behind the trailing-edge corners; N_w rows of dx from there.
    The lumped rate weighting is written out per panel.
    """
    P, S, nr = lat.n_panels, lat.n_strips, wake.n_rows
    W = nr * S
    dx = wake.row_length
    K1 = bound_influence(lat)
    start = [c[-1] + [0.25 * dx, 0.0, 0.0] for c in lat.corners]
    shed = tuple(np.stack([lat.trailing_edge_vertices(i), st]) for i, st in enumerate(start))
    rows = tuple(st[None] + np.arange(nr + 1)[:, None, None] * [dx, 0.0, 0.0] for st in start)
    K2 = wake_influence(lat, shed).reshape(P, S)
    K3 = wake_influence(lat, rows).reshape(P, W)
    Cr = np.zeros((P, P))        # d(potential jump)/dt integrated over the panel: 3/4 own, 1/4 upstream
    for p in range(P):
        Cr[p, p] = -0.75 * rho * lat.areas[p]
        if lat.upstream_panel[p] >= 0:
            Cr[p, lat.upstream_panel[p]] = -0.25 * rho * lat.areas[p]
    K6 = np.zeros((W, W))
    K7 = np.zeros((W, S))
    for m in range(nr):          # Eq. (73), row 0 = shed row
        for j in range(S):
            r = m * S + j
            K6[r, r] = -U / dx
            if m == 0:
                K7[r, j] = U / dx
            else:
                K6[r, r - S] = U / dx
    Cg = np.zeros((P, P))        # Kutta-Joukowski on each bound segment, written out per panel
    up = lat.upstream_panel
    for p in range(P):
        c = rho * lat.normals[p] @ np.cross([U, 0.0, 0.0], lat.bound_vectors[p])
        Cg[p, p] += c
        if up[p] >= 0:
            Cg[p, up[p]] -= c
    te = lat.trailing_edge_panels
    out = []
    for w in omegas:
        s = 1j * w
        A = np.zeros((P + S + W, P + S + W), dtype=complex)
        A[:P, :P], A[:P, P:P + S], A[:P, P + S:] = K1, K2, K3
        A[P + np.arange(S), te] = -1.0
        A[P:P + S, P:P + S] = np.eye(S)
        A[P + S:, P:P + S] = -K7
        A[P + S:, P + S:] = s * np.eye(W) - K6
        rhs = np.zeros((P + S + W, P))
        rhs[:P] = -np.eye(P)
        X = np.linalg.solve(A, rhs)
        gb = X[:P]
        out.append(Cg @ gb + s * Cr @ gb)
    return np.array(out)


def test_scaled_blocks_equal_independent_assembly_at_explicit_speed():
    # speed-free blocks built once, scaled to U = 7.3 (Eq. 19), vs the un-eliminated
    # descriptor assembled with U inside K6, K7 and C_Gamma: both are exact, so only
    # rounding of two different linear solves separates them (1e-12)
    lat = _folded(True, nu=2, nv=3)
    wake = WakeSettings.from_chords(8, 0.3, C)
    rho, U = 1.225, 7.3
    lin = build_linear(lat, wake, density=rho)
    om = np.array([0.0, 0.7, 13.0, 300.0])
    ref = _independent_frf(lat, lin, wake, U, rho, om)
    got = lin.frequency_response(om, U)
    scale = np.abs(ref).max(axis=(1, 2))[:, None, None]
    assert np.max(np.abs(got - ref) / scale) < 1e-12
    # the scaled blocks are literally U times the speed-free ones
    blk = lin.scaled(U)
    np.testing.assert_array_equal(blk.A, U * lin.A1)
    np.testing.assert_array_equal(blk.Ddot, lin.Ddot1)
    # density sits linearly in C1, D1, Ddot1 and nowhere else
    lin2 = build_linear(lat, wake, density=2 * rho)
    np.testing.assert_allclose(lin2.C1, 2 * lin.C1, rtol=1e-13, atol=1e-13 * np.abs(lin.C1).max())
    np.testing.assert_allclose(lin2.A1, lin.A1, rtol=0, atol=0)


def test_structure_factors_and_woodbury_frf():
    lat = _rect(True)
    lin = build_linear(lat, WakeSettings.from_chords(15, 0.3, C))
    # A1 = S1 + rank-S feedback, B1 = E0 (.) : the exposed factors reproduce the dense blocks
    S1, left, right = lin.wake_generator_factors()
    np.testing.assert_allclose(S1.toarray() + left @ right, lin.A1, rtol=0, atol=1e-14 * np.abs(lin.A1).max())
    assert S1.nnz == 2 * lin.n_states - lin.n_strips and left.shape[1] == lin.n_strips  # bidiagonal, rank S
    np.testing.assert_allclose(lin.input_left @ lin.input_right, lin.B1, rtol=0, atol=1e-15 * np.abs(lin.B1).max())
    # Woodbury resolvent vs dense solve of (sI - A_w): rounding only
    om = [0.3, 10.0, 200.0]
    Gd = lin.frequency_response(om, 11.0, dense=True)
    Gw = lin.frequency_response(om, 11.0)
    np.testing.assert_allclose(Gw, Gd, rtol=1e-10, atol=1e-11 * np.abs(Gd).max())
    # a free wake row decays at U/dx: the transport diagonal is -1/dx (Eq. 73)
    np.testing.assert_allclose(lin.transport.diagonal(), -1 / (0.3 * C), rtol=1e-14)


def test_wake_generator_is_stable():
    # convected vorticity cannot grow: every eigenvalue of A1 (Eq. 72b) has a negative real
    # part (the transport alone is triangular with eigenvalue -1/dx, Eq. 73; the rank-S
    # shed-row feedback must not destabilize it)
    lat = _rect(True, nu=4, nv_half=6)
    wake = WakeSettings.from_chords(40, 0.3, C)
    lin = build_linear(lat, wake)
    lam = np.linalg.eigvals(lin.A1)
    assert lam.real.max() < 0


@pytest.mark.parametrize("make", [
    lambda: WakeSettings(0, 0.05), lambda: WakeSettings(5, 0.0), lambda: WakeSettings(5, -0.1),
    lambda: WakeSettings.from_chords(5, 0.0, C), lambda: WakeSettings.from_chords(5, -0.3, C),
    lambda: WakeSettings(5, float("nan")),
    lambda: build_linear(_rect(True, 2, 2), WakeSettings(3, 0.05), density=0.0),
    lambda: build_linear(_rect(True, 2, 2), WakeSettings(3, 0.05), rate_weighting="panel"),
    lambda: build_linear(_rect(True, 2, 2), WakeSettings(3, 0.05)).frequency_response([1.0], 0.0),
    lambda: build_linear(_rect(True, 2, 2), WakeSettings(3, 0.05)).scaled(-1.0),
])
def test_bad_input_raises(make):
    with pytest.raises(AeroInputError):
        make()


def test_constructor_checks_block_shapes():
    from dataclasses import replace
    lin = build_linear(_rect(True, 2, 2), WakeSettings(3, 0.05))
    with pytest.raises(AeroInputError, match="C1 must have shape"):
        replace(lin, C1=lin.C1[:, :-1])


def test_pressure_rate_block_tends_to_theodorsen_apparent_mass():
    # As s -> oo, G_a(s) = s Ddot_w + D_w + O(1/s) (Eq. 75), and Theodorsen's plunge lift is
    # pi rho b^2 dw/dt + 2 pi rho U b C(k) w with |C| bounded: the s-coefficient per unit span
    # of a 2-D section is the apparent mass pi rho b^2 (Bisplinghoff-Ashley-Halfman Ch. 5).
    # Mid-span of an AR-200 wing, lumped rate weighting (aero.linear.circulation_rate_pressure;
    # the s-coefficient does not depend on the wake rows beyond the shed row): the error is
    # first order in the chordwise panel size (measured 10.0 %, 5.4 %, 2.8 % for 8, 16, 32
    # panels; 12.5 %, 6.25 %, 3.1 % with "ring"), so assert the observed order and that the
    # Richardson extrapolation is within 1 % (measured 0.25 %).
    c, rho, aspect, nv = 1.0, 1.0, 200.0, 8
    ratios = []
    for nu in (8, 16, 32):
        lat = build_lattice([Surface(flat_chart([0, 0, 0], [0, aspect * c / 2, 0], c), nu, nv)], mirror=True)
        lin = build_linear(lat, WakeSettings.from_chords(4, 1.0 / nu, c), density=rho)
        f = lin.Ddot1 @ np.ones(lat.n_panels)
        per_span = np.bincount(lat.strip_of_panel, weights=f)[0] / (aspect * c / 2 / nv)
        ratios.append(per_span / (np.pi * rho * (c / 2) ** 2))
    e = np.array(ratios) - 1
    order = np.log2(e[1] / e[2])
    assert 0.8 < order < 1.2
    assert abs(2 * ratios[2] - ratios[1] - 1) < 0.01
