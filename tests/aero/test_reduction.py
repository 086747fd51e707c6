"""Wake reduction (paper Eq. 26, 29, 35, 78) on UVLM-structured test systems.

The synthetic systems have the structure of Appendix C: per-strip
first-order row transport S1 (Eq. 73, bidiagonal / row spacing), a
low-rank feedback through the newly shed row (A1 = S1 + L R, rank = strips),
B1 = L M (inputs reach the wake only through the shed row) and a dense C1
whose wake influence decays with the distance of the row from the trailing
edge. References are the dense Lyapunov solutions and direct evaluations of
the transfer function.
"""
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

from aero.errors import AeroInputError
from aero.gramians import SparsePlusLowRank, gramian_factor, input_family_factor, transpose_of
from aero.linear import WakeSettings, build_linear
from aero.reduction import (
    balanced_truncation,
    common_basis,
    frequency_grid,
    frf_error,
    project_wake,
    reduce_wake,
    transfer,
)

SEMICHORD = 0.09  # Z-fold card, Table 2
BASELINE_CARD = Path(__file__).resolve().parents[2] / "models" / "zfold_baseline.toml"


def structured_wake(strips=6, rows=20, dx=0.054, cp_per_strip=4, coupling=0.4, seed=0):
    """Random stable (A1, B1, C1, D1, Ddot1) with the UVLM wake structure.

    State order: row-major, index = row * strips + strip. ``coupling`` scales
    the shed-row feedback (the wake's induced reduction of the trailing-edge
    circulation), ~1/(1+row)^2 in row distance and smooth across strips.
    """
    rng = np.random.default_rng(seed)
    n = strips * rows
    transport = sp.diags([-np.ones(rows), np.ones(rows - 1)], [0, -1]) / dx
    s1 = sp.kron(transport, sp.identity(strips)).tocsc()
    left = np.zeros((n, strips))
    left[:strips] = np.eye(strips) / dx
    decay = 1.0 / (1.0 + np.arange(rows)) ** 2
    j = np.arange(strips)
    spread = np.exp(-0.5 * ((j[:, None] - j[None, :]) / 1.5) ** 2)
    spread /= spread.sum(axis=1, keepdims=True)
    right = -coupling * np.kron(decay[None, :], spread) * (1 + 0.1 * rng.standard_normal((strips, n)))
    m = strips * cp_per_strip
    shed_gain = np.kron(spread, np.ones((1, cp_per_strip))) * (1 + 0.2 * rng.standard_normal((strips, m)))
    b1 = left @ shed_gain
    chordwise = np.linspace(1.0, 0.2, cp_per_strip)[:, None]
    c1 = np.kron(np.sqrt(decay)[None, :], np.kron(spread, chordwise))
    c1 = c1 * (1 + 0.1 * rng.standard_normal(c1.shape))
    d1 = rng.standard_normal((m, m))
    ddot1 = 0.01 * rng.standard_normal((m, m))
    return SparsePlusLowRank(s1, left, right), b1, c1, d1, ddot1


@pytest.fixture(scope="module")
def small():
    return structured_wake()


def test_structured_shifted_solve_matches_dense(small):
    a1, b1, *_ = small
    dense = a1.toarray()
    for p in (3.0, 2.0 + 5.0j):
        x = a1.shifted_solver(p)(b1)
        ref = np.linalg.solve(dense + p * np.eye(dense.shape[0]), b1)
        # SMW with a well-conditioned k x k capacitance matrix: round-off level
        assert np.linalg.norm(x - ref) <= 1e-12 * np.linalg.norm(ref)


def test_banded_triangular_and_general_shifted_solves_match_dense(small):
    # the uniform row transport is alpha I + beta N (N: shift by one row of strips), lower
    # triangular with bandwidth = strips, its transpose upper: both take the Toeplitz-series
    # path; with one row length changed it is banded but not uniform (LAPACK tbtrs path); a
    # sparse part with one entry above the diagonal is not triangular (sparse LU path)
    a0, b1, *_ = small
    a1 = SparsePlusLowRank(a0.sparse, a0.left, a0.right, triangular=True)
    at = transpose_of(a1)
    s = a1.sparse.tolil()
    s[0, a1.shape[0] - 1] = 0.3 / 0.054
    general = SparsePlusLowRank(s.tocsc(), a1.left, a1.right, triangular=True)
    s = a1.sparse.tolil()
    s[10, 10] *= 1.5
    banded = SparsePlusLowRank(s.tocsc(), a1.left, a1.right, triangular=True)
    assert a1._band[:2] == ("L", 6) and at._band[:2] == ("U", 6) and general._band is None
    assert a1._uniform_shift is not None and at._uniform_shift is not None
    assert banded._band[:2] == ("L", 6) and banded._uniform_shift is None
    for op in (a0, a1, at, banded, general):  # a0: the default sparse LU path
        dense = op.toarray()
        for p in (3.0, 2.0 + 5.0j):
            x = op.shifted_solver(p)(b1)
            ref = np.linalg.solve(dense + p * np.eye(dense.shape[0]), b1)
            assert np.linalg.norm(x - ref) <= 1e-12 * np.linalg.norm(ref)


def test_input_family_factor_matches_dense_lyapunov_for_any_shed_row_input():
    # one ADI run on the shed-row injection L serves every input B = L G: the gramian of
    # (A1, L G) from the shared blocks equals the dense Lyapunov solution (tolerance as the
    # separate ADI below: residual 1e-10, two orders of margin for the transport's non-normality)
    a1, *_ = structured_wake(strips=10, rows=30)  # n = 300
    dense = a1.toarray()
    fam = input_family_factor(a1, a1.left)
    rng = np.random.default_rng(5)
    for m in (3, 14):
        g = rng.standard_normal((10, m))
        b = a1.left @ g
        z = fam.factor(g)
        assert z.residual <= 1e-10 and z.factor.shape[1] == fam.blocks.shape[1] * m
        ref = sla.solve_continuous_lyapunov(dense, -b @ b.T)
        assert np.linalg.norm(z.toarray() - ref, 2) / np.linalg.norm(ref, 2) < 1e-8
    with pytest.raises(AeroInputError):
        fam.factor(np.ones((9, 2)))


def test_low_rank_gramians_match_dense_lyapunov():
    a1, b1, c1, *_ = structured_wake(strips=10, rows=30)  # n = 300
    dense = a1.toarray()
    p_ref = sla.solve_continuous_lyapunov(dense, -b1 @ b1.T)
    q_ref = sla.solve_continuous_lyapunov(dense.T, -c1.T @ c1)
    zp = gramian_factor(a1, b1, method="adi", tol=1e-10, rank_tol=1e-8)
    zq = gramian_factor(transpose_of(a1), c1.T, method="adi", tol=1e-10, rank_tol=1e-8)
    assert zp.method == zq.method == "adi"
    # ADI stops at residual 1e-10 ||B^T B||; for this well-damped generator
    # (eigenvalues in Re < -2 / m) the gramian error is of the same order, and
    # compression drops eigenvalues below rank_tol^2 = 1e-16 relative. 1e-8 leaves
    # two orders of margin for the non-normality of the transport.
    for z, ref in ((zp, p_ref), (zq, q_ref)):
        err = np.linalg.norm(z.toarray() - ref, 2) / np.linalg.norm(ref, 2)
        assert err < 1e-8
    # B1 = L M enters through the shed row only: P is genuinely low rank
    assert zp.rank < 0.8 * dense.shape[0]


def test_pure_transport_chain_without_low_rank_term():
    # one strip of Eq. (73) alone (a plain scipy.sparse generator): a delay line
    rows = 50
    s1 = sp.diags([-np.ones(rows), np.ones(rows - 1)], [0, -1]).tocsc() / 0.054
    b1 = np.zeros((rows, 1))
    b1[0] = 1.0 / 0.054
    z = gramian_factor(s1, b1, method="adi")
    ref = sla.solve_continuous_lyapunov(s1.toarray(), -b1 @ b1.T)
    # same tolerance argument as above (residual 1e-10)
    assert np.linalg.norm(z.toarray() - ref, 2) < 1e-8 * np.linalg.norm(ref, 2)


def test_dense_path_factor_reproduces_gramian(small):
    a1, b1, *_ = small
    z = gramian_factor(a1, b1, method="dense", rank_tol=1e-12)
    ref = sla.solve_continuous_lyapunov(a1.toarray(), -b1 @ b1.T)
    # eigen-factor of the same solve: only the rank cut (1e-24 relative) differs
    assert np.linalg.norm(z.toarray() - ref, 2) <= 1e-12 * np.linalg.norm(ref, 2)


@pytest.mark.parametrize("method", ["dense", "adi"])
def test_biorthogonality_and_projection(small, method):
    a1, b1, c1, *_ = small
    bt = balanced_truncation(a1, b1, c1, 10, method=method)
    assert np.abs(bt.W.T @ bt.V - np.eye(10)).max() < 1e-10
    # reduced gramians of a balanced realization are diag(hsv[:r]): check via a
    # dense Lyapunov solve of the reduced system (independent of the factors)
    p_r = sla.solve_continuous_lyapunov(bt.a1r, -bt.b1r @ bt.b1r.T)
    q_r = sla.solve_continuous_lyapunov(bt.a1r.T, -bt.c1r.T @ bt.c1r)
    sig = np.diag(bt.retained_hsv)
    # the (1,1) block of the balanced Lyapunov equations is exactly the reduced
    # one, so the reduced gramians equal diag(hsv[:r]) up to the gramian accuracy
    # (ADI residual 1e-10; measured 3e-15 dense, 3e-11 ADI, relative to hsv[0])
    assert np.abs(p_r - sig).max() < 1e-9 * bt.hsv[0]
    assert np.abs(q_r - sig).max() < 1e-9 * bt.hsv[0]


def test_adi_and_dense_balancing_agree(small):
    a1, b1, c1, *_ = small
    bd = balanced_truncation(a1, b1, c1, 6, method="dense")
    ba = balanced_truncation(a1, b1, c1, 6, method="adi")
    # HSVs from gramians accurate to ~1e-10 relative
    assert np.allclose(ba.hsv[:10], bd.hsv[:10], rtol=1e-8, atol=0)
    g = frequency_grid(SEMICHORD, 1.0, count=20)
    zd, zp = np.zeros((b1.shape[1],) * 2), np.zeros((b1.shape[1],) * 2)
    gd = transfer(bd.a1r, bd.b1r, bd.c1r, zd, zp, 1.0, g.omega)
    ga = transfer(ba.a1r, ba.b1r, ba.c1r, zd, zp, 1.0, g.omega)
    assert np.abs(ga - gd).max() < 1e-7 * np.abs(gd).max()


def test_structured_transfer_matches_dense_formula(small):
    a1, b1, c1, d1, ddot1 = small
    speed = 7.3
    omega = np.array([0.3, 5.0, 90.0])
    g = transfer(a1, b1, c1, d1, ddot1, speed, omega)
    dense = a1.toarray()
    n = dense.shape[0]
    for i, w in enumerate(omega):
        ref = speed * c1 @ np.linalg.solve(1j * w * np.eye(n) - speed * dense, speed * b1) + speed * d1 + 1j * w * ddot1
        assert np.abs(g[i] - ref).max() < 1e-11 * np.abs(ref).max()


def test_glover_bound_and_dc_gain(small):
    a1, b1, c1, *_ = small
    zero = np.zeros((c1.shape[0], b1.shape[1]))
    # strictly proper speed-free part on a dense grid of s' = i omega / U incl. 0
    omega = np.concatenate([[0.0], np.geomspace(1e-2, 1e3, 300)])
    g = transfer(a1, b1, c1, zero, zero, 1.0, omega)
    dc_err = []
    for r in range(1, 13):
        bt = balanced_truncation(a1, b1, c1, r, method="dense")
        gr = transfer(bt.a1r, bt.b1r, bt.c1r, zero, zero, 1.0, omega)
        err = np.linalg.norm(g - gr, 2, axis=(1, 2))
        # Glover: ||G - G_r||_inf <= 2 sum_{i>r} sigma_i (sampled max is below the sup)
        assert err.max() <= bt.error_bound()
        dc_err.append(err[0] / np.linalg.norm(g[0], 2))
    # the DC gain approaches the full one: overall decrease by more than 10x
    assert dc_err[-1] < 0.1 * dc_err[0]
    assert dc_err[-1] < 2e-2


def test_frf_error_falls_with_order_and_vanishes_at_full_order():
    a1, b1, c1, d1, ddot1 = structured_wake(strips=3, rows=8, seed=2)  # n = 24
    speed = 5.0
    grid = frequency_grid(SEMICHORD, speed)
    g = transfer(a1, b1, c1, d1, ddot1, speed, grid.omega)
    errors = []
    for r in range(1, 13):
        bt = balanced_truncation(a1, b1, c1, r, method="dense", rank_tol=1e-14)
        errors.append(frf_error(g, transfer(bt.a1r, bt.b1r, bt.c1r, d1, ddot1, speed, grid.omega), grid.weights))
    errors = np.array(errors)
    assert np.all(np.diff(errors) < 0)
    full = balanced_truncation(a1, b1, c1, 24, method="dense", rank_tol=1e-14)
    e_full = frf_error(g, transfer(full.a1r, full.b1r, full.c1r, d1, ddot1, speed, grid.omega), grid.weights)
    # full order: a similarity transform of the full model; only round-off amplified
    # by the balancing condition number sqrt(hsv[0]/hsv[-1]) remains
    assert e_full < 1e-6


@pytest.mark.parametrize("method", ["dense", "adi"])
def test_speed_independence_of_the_balanced_basis(small, method):
    a1, b1, c1, *_ = small
    speed = 7.3
    scaled = SparsePlusLowRank(speed * a1.sparse, speed * a1.left, a1.right)
    b1_bt = balanced_truncation(a1, b1, c1, 8, method=method)
    # ADI: Ritz values and hence shifts scale by U, the iterates by sqrt(U)
    bu = balanced_truncation(scaled, speed * b1, speed * c1, 8, method=method)
    # gramians scale by U, hence the HSVs; the balancing transformation does not
    assert np.allclose(bu.hsv[:20], speed * b1_bt.hsv[:20], rtol=1e-9, atol=0)
    assert np.abs(bu.V - b1_bt.V).max() < 1e-8 * np.abs(b1_bt.V).max()
    assert np.abs(bu.W - b1_bt.W).max() < 1e-8 * np.abs(b1_bt.W).max()
    assert np.abs(bu.a1r - speed * b1_bt.a1r).max() < 1e-8 * np.abs(speed * b1_bt.a1r).max()


def test_common_basis_of_copies_reproduces_single_sample(small):
    a1, b1, c1, d1, ddot1 = small
    bt = balanced_truncation(a1, b1, c1, 6, method="dense")
    speed = 7.3
    scaled = balanced_truncation(SparsePlusLowRank(speed * a1.sparse, speed * a1.left, a1.right),
                                 speed * b1, speed * c1, 6, method="dense")
    grid = frequency_grid(SEMICHORD, 4.0, count=25)
    g_single = transfer(bt.a1r, bt.b1r, bt.c1r, d1, ddot1, 4.0, grid.omega)
    # exact copies, and the same geometry sampled at two speeds (weights differ by U)
    as_tuple = (bt.V, bt.W, bt.retained_hsv)   # the (V_a, W_a, Sigma_a) form of Eq. (78)
    for samples in ([bt, bt, bt], [bt, scaled], [as_tuple, as_tuple]):
        cb = common_basis(samples, 6)
        assert np.abs(cb.W.T @ cb.V - np.eye(6)).max() < 1e-10
        a1r, b1r, c1r = project_wake(a1, b1, c1, cb.V, cb.W)
        g_common = transfer(a1r, b1r, c1r, d1, ddot1, 4.0, grid.omega)
        assert np.abs(g_common - g_single).max() < 1e-8 * np.abs(g_single).max()


def test_common_basis_over_a_parameter_band_is_biorthogonal_and_accurate():
    # three samples of a local band: shed-row coupling 0.40 +- 5 % (the paper's
    # local charts span +-0.05 in eps_A and +-2.5 deg in fold angle)
    systems = [structured_wake(coupling=c, seed=0) for c in (0.38, 0.40, 0.42)]
    samples = [balanced_truncation(a, b, c, 8, method="dense") for a, b, c, *_ in systems]
    speed = 4.0
    grid = frequency_grid(SEMICHORD, speed, count=30)
    for r in (4, 6, 8):
        cb = common_basis(samples, r)
        assert np.abs(cb.W.T @ cb.V - np.eye(r)).max() < 1e-10
        for a, b, c, d, dd in systems:
            g = transfer(a, b, c, d, dd, speed, grid.omega)
            ar, br, cr = project_wake(a, b, c, cb.V, cb.W)
            own = balanced_truncation(a, b, c, r, method="dense")
            e_common = frf_error(g, transfer(ar, br, cr, d, dd, speed, grid.omega), grid.weights)
            e_own = frf_error(g, transfer(own.a1r, own.b1r, own.c1r, d, dd, speed, grid.omega), grid.weights)
            # one fixed basis for the band costs little against each sample's own
            # balancing at the same order: measured within 1 %; 3 % allows for the
            # +-5 % parameter spread rotating the dominant directions
            assert e_common < 1.03 * e_own


def test_ports_and_grid():
    a1, b1, c1, d1, ddot1 = structured_wake(strips=3, rows=8)
    rng = np.random.default_rng(5)
    p_in = rng.standard_normal((b1.shape[1], 3))
    p_out = rng.standard_normal((2, c1.shape[0]))
    grid = frequency_grid(SEMICHORD, 3.0, count=11)
    g = transfer(a1, b1, c1, d1, ddot1, 3.0, grid.omega)
    gp = transfer(a1, b1, c1, d1, ddot1, 3.0, grid.omega, p_in=p_in, p_out=p_out)
    assert np.abs(gp - p_out @ g @ p_in).max() < 1e-12 * np.abs(gp).max()
    # trapezoidal weights in ln k integrate d(ln k) exactly over [k_min, k_max]
    assert grid.weights.sum() == pytest.approx(np.log(2.0 / 0.01), rel=1e-14)
    assert grid.omega == pytest.approx(grid.k * 3.0 / SEMICHORD, rel=1e-14)
    # Eq. (29) against a hand-computed two-frequency example: errors 3 and 4 on
    # unit references with weights 1 and 3 -> 100 sqrt((9 + 3*16)/(1 + 3))
    ref = np.ones((2, 1, 1), complex)
    app = ref + np.array([3.0, 4.0j])[:, None, None]
    assert frf_error(ref, app, np.array([1.0, 3.0])) == pytest.approx(100 * np.sqrt(57 / 4), rel=1e-14)


def test_bad_input_raises(small):
    a1, b1, c1, *_ = small
    with pytest.raises(AeroInputError, match="C1"):
        balanced_truncation(a1, b1, c1[:, :-1], 3)
    with pytest.raises(AeroInputError, match="order"):
        balanced_truncation(a1, b1, c1, 0)
    with pytest.raises(AeroInputError, match="not stable"):
        gramian_factor(np.eye(4), np.ones((4, 1)), method="dense")
    with pytest.raises(AeroInputError, match="speed"):
        frequency_grid(SEMICHORD, -1.0)
    bt = balanced_truncation(a1, b1, c1, 4, method="dense")
    with pytest.raises(AeroInputError, match="order"):
        common_basis([bt, bt], 9)
    with pytest.raises(AeroInputError, match="V\\[1\\]"):
        common_basis([bt, (bt.V[:-1], bt.W[:-1], bt.retained_hsv)], 2)
    with pytest.raises(AeroInputError, match="right factor"):
        SparsePlusLowRank(sp.identity(4), np.ones((4, 2)), np.ones((1, 4)))


# --- the baseline Z-fold surface (Table 2) with the real linear UVLM (aero.linear) ---

def baseline_lattice(fold_deg):
    """Z-fold baseline surface of the card (zfold_mbs.coupling.geometry charts): 3 components
    0.75 m x 0.18 m, 8 span x 6 chord panels each, component k+1 turned about x at
    the joint by +phi then -phi relative (Z shape), mirrored about y = 0."""
    from zfold_mbs.card import load_card
    from zfold_mbs.coupling.geometry import undeformed_lattice

    card = load_card(BASELINE_CARD)
    assert (card.grid.span_panels_per_component, card.grid.chord_panels, card.grid.wake_rows) == (8, 6, 24)
    return undeformed_lattice(card, np.deg2rad(fold_deg))


def baseline_linear(fold_deg):
    # 24 wake rows at 0.30 chord (Table 2)
    return build_linear(baseline_lattice(fold_deg), WakeSettings.from_chords(24, 0.30, 0.18), density=1.225,
                        keep_operators=False)


@pytest.fixture(scope="module")
def zfold30():
    lin = baseline_linear(30.0)
    a1 = SparsePlusLowRank(*lin.wake_generator_factors())
    return lin, a1, balanced_truncation(a1, lin.B1, lin.C1, 10)


def test_zfold_transfer_matches_linear_uvlm(zfold30):
    lin, a1, _ = zfold30
    omega = np.array([0.0, 3.0, 40.0])
    g = transfer(a1, lin.B1, lin.C1, lin.D1, lin.Ddot1, 5.0, omega)
    # independent evaluation in aero.linear (dense resolvent): round-off only
    ref = lin.frequency_response(omega, 5.0, dense=True)
    assert np.abs(g - ref).max() < 1e-10 * np.abs(ref).max()


def test_zfold_frf_error_falls_with_wake_order(zfold30):
    lin, a1, bt = zfold30
    speed = 5.0
    grid = frequency_grid(SEMICHORD, speed)   # k = 0.01 .. 2, 60 points, trapezoidal in ln k
    g = transfer(a1, lin.B1, lin.C1, lin.D1, lin.Ddot1, speed, grid.omega)
    zero = np.zeros_like(lin.D1)
    g_sp = transfer(a1, lin.B1, lin.C1, zero, zero, speed, grid.omega)
    errors = []
    for r in range(1, 11):
        # balanced truncation is nested: order r = leading r balanced directions
        ar, br, cr = project_wake(a1, lin.B1, lin.C1, bt.V[:, :r], bt.W[:, :r])
        errors.append(frf_error(g, transfer(ar, br, cr, lin.D1, lin.Ddot1, speed, grid.omega), grid.weights))
        # Glover on the strictly proper part at speed U: ||G - G_r||_inf <= 2 U sum_{i>r} hsv_i
        err_sp = np.linalg.norm(g_sp - transfer(ar, br, cr, zero, zero, speed, grid.omega), 2, axis=(1, 2))
        assert err_sp.max() <= speed * 2.0 * bt.hsv[r:].sum()
    errors = np.array(errors)
    # panel ports (identity). Measured with aero.linear at 4b1663b:
    # 3.56 2.25 1.49 1.03 0.78 0.64 0.50 0.40 0.32 0.25 %; at 09a9ba5 (shed row
    # ends dx/4 behind the trailing edge: stronger wake feedback, slower HSV decay):
    # 7.24 5.47 4.33 3.60 3.14 2.84 2.62 2.45 2.31 2.19 %. The 1 % at r_w = 8
    # is asserted on the generalized transfer (ports), as Eq. (29) is defined.
    assert np.all(np.diff(errors) < 0)
    # Eq. (29) on a reduced-frequency grid is speed independent: G/U depends on k only
    g20 = transfer(a1, lin.B1, lin.C1, lin.D1, lin.Ddot1, 20.0, frequency_grid(SEMICHORD, 20.0).omega)
    ar, br, cr = project_wake(a1, lin.B1, lin.C1, bt.V[:, :8], bt.W[:, :8])
    g20r = transfer(ar, br, cr, lin.D1, lin.Ddot1, 20.0, frequency_grid(SEMICHORD, 20.0).omega)
    assert frf_error(g20, g20r, grid.weights) == pytest.approx(errors[7], rel=1e-9)


def test_zfold_dc_gain_and_low_rank_gramians(zfold30):
    lin, a1, bt = zfold30
    speed = 5.0
    g0 = lin.static_gain(speed)   # dense D_w - C_w A_w^-1 B_w in aero.linear
    dc = []
    for r in (2, 4, 6, 8, 10):
        ar, br, cr = project_wake(a1, lin.B1, lin.C1, bt.V[:, :r], bt.W[:, :r])
        gr = transfer(ar, br, cr, lin.D1, lin.Ddot1, speed, [0.0])[0]
        # the DC error is bounded by Glover's H-infinity bound (D1 is common)
        assert np.linalg.norm(gr - g0, 2) <= speed * 2.0 * bt.hsv[r:].sum()
        dc.append(np.linalg.norm(gr - g0) / np.linalg.norm(g0))
    # ... and the reduced DC gain approaches the full one
    assert np.all(np.diff(dc) < 0)
    # the ADI gramians of the 576-state wake against the dense Lyapunov solves
    assert bt.controllability.method == "adi"
    dense = balanced_truncation(a1, lin.B1, lin.C1, 10, method="dense")
    # HSVs from gramians with relative residual 1e-10: agree to ~1e-9
    assert np.allclose(bt.hsv[:20], dense.hsv[:20], rtol=1e-7, atol=0)
    assert np.abs(bt.W.T @ bt.V - np.eye(10)).max() < 1e-10


def test_zfold_common_basis_over_a_fold_band(zfold30):
    models = [zfold30[0], baseline_linear(27.5), baseline_linear(32.5)]
    samples = [zfold30[2]] + [reduce_wake(m, 8) for m in models[1:]]
    grid = frequency_grid(SEMICHORD, 5.0, count=30)
    for r in (4, 8):
        cb = common_basis(samples, r)
        assert np.abs(cb.W.T @ cb.V - np.eye(r)).max() < 1e-10
        for lin, own in zip(models, samples):
            a1 = SparsePlusLowRank(*lin.wake_generator_factors())
            g = transfer(a1, lin.B1, lin.C1, lin.D1, lin.Ddot1, 5.0, grid.omega)
            ar, br, cr = project_wake(a1, lin.B1, lin.C1, cb.V, cb.W)
            ao, bo, co = project_wake(a1, lin.B1, lin.C1, own.V[:, :r], own.W[:, :r])
            e_common = frf_error(g, transfer(ar, br, cr, lin.D1, lin.Ddot1, 5.0, grid.omega), grid.weights)
            e_own = frf_error(g, transfer(ao, bo, co, lin.D1, lin.Ddot1, 5.0, grid.omega), grid.weights)
            # +-2.5 deg of fold (the paper's local chart width) barely rotates the
            # dominant wake directions: measured within 0.3 % (before the shed-row fix) / 0.05 % (after)
    # of the own basis; 2 %
            assert e_common < 1.02 * e_own


def heave_pitch_ports(lattice, axis_x):
    """Per-component generalized ports: inputs heave rate and pitch rate about the
    spanwise axis at ``x = axis_x`` (normal velocity ``-1`` and ``-(x_cp - axis_x)``),
    outputs normal force and nose-up moment about the same axis. (m, 6), (6, p)."""
    n = lattice.n_panels
    p_in, p_out = np.zeros((n, 6)), np.zeros((6, n))
    xc, xf = lattice.collocation[:, 0], lattice.force_points[:, 0]
    for s in range(lattice.n_surfaces):
        idx = lattice.panel_index(s).ravel()
        p_in[idx, 2 * s], p_in[idx, 2 * s + 1] = -1.0, -(xc[idx] - axis_x)
        p_out[2 * s, idx], p_out[2 * s + 1, idx] = 1.0, -(xf[idx] - axis_x)
    return p_in, p_out


def test_zfold_port_balancing_on_the_generalized_transfer(zfold30):
    lin, a1, bt_panel = zfold30
    # structural axis at x_S/c = 0.25 - eps_A = 0.45 (eps_A = -0.20, P1 of Eq. 28)
    p_in, p_out = heave_pitch_ports(baseline_lattice(30.0), 0.45 * 0.18)
    bt_port = reduce_wake(lin, 8, p_in=p_in, p_out=p_out)
    grid = frequency_grid(SEMICHORD, 5.0)
    blocks = (lin.B1, lin.C1)
    g = transfer(a1, *blocks, lin.D1, lin.Ddot1, 5.0, grid.omega, p_in=p_in, p_out=p_out)

    def error(bt, r):
        ar, br, cr = project_wake(a1, *blocks, bt.V[:, :r], bt.W[:, :r])
        return frf_error(g, transfer(ar, br, cr, lin.D1, lin.Ddot1, 5.0, grid.omega, p_in=p_in, p_out=p_out),
                         grid.weights)

    e_port = np.array([error(bt_port, r) for r in range(1, 9)])
    e_panel = np.array([error(bt_panel, r) for r in range(1, 9)])
    # measured port-balanced, aero.linear at 4b1663b: 5.54 2.14 0.20 0.21 0.12 0.10
    # 0.07 0.06 % (panel-balanced 5.70 2.66 1.66 1.61 1.58 1.38 0.87 0.86 %); at
    # 09a9ba5: 19.98 11.02 2.08 1.11 0.52 0.08 0.08 0.05 %
    # (panel-balanced 19.9 11.0 2.66 1.69 1.47 1.47 1.47 1.47 %). The paper's
    # baseline (r_w = 4, its structural ports) has 0.24-0.39 % (Table 3).
    assert np.all(e_port[2:] < e_panel[2:])
    assert e_port[7] < e_port[3] < e_port[1]   # falls with r_w
    assert e_port[7] < 1.0                      # Eq. (29) target: below 1 % at r_w = 8
