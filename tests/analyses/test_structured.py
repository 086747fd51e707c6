"""Structured wake generator A1 = S + L R, B1 = L_B R_B: shifted solves, Schur complement,
targeted pairs and flutter speeds against dense references (Eq. 19-22, 37)."""
import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import analyses.tracking as tracking
from _descriptor_models import random_primitives
from analyses.descriptor import assemble
from analyses.eigen import TargetedSolver, eig_dense, residuals
from analyses.errors import AnalysisInputError
from analyses.flutter import divergence_speeds, flutter_analysis
from analyses.sensitivity import dlambda_dspeed
from analyses.structured import StructuredGenerator
from analyses.tracking import track_branches

N_ROWS, N_STRIPS = 20, 15        # n_w = 300 wake states


def structured_primitives(seed=1, same_input=True, uniform=True, n_rows=N_ROWS, n_strips=N_STRIPS, dx=0.3):
    """Constructed set with a transported-wake structure (nothing here is a reference value).

    S: block lower bidiagonal row transport (n_rows rows of n_strips strips, rate 1/dx;
    `uniform=False` gives every state its own rate, so S is not a shifted nilpotent and
    the sparse-LU path is exercised); L injects into the first row, R is a small decaying
    feedback; B1 = L_B R_B with L_B = L (a wake driven through its first row) or a
    different 3-column L_B over the first two rows. Structure from random_primitives.
    """
    n_w = n_rows * n_strips
    base = random_primitives(seed, n_q=6, m=12, n_w=n_w)
    rng = np.random.default_rng(100 + seed)
    g = np.full(n_w, 1 / dx) if uniform else (1 + 0.5 * rng.random(n_w)) / dx
    S1 = sp.diags([-g, g[n_strips:]], [0, -n_strips], format="csr")
    L = np.zeros((n_w, n_strips))
    L[:n_strips] = np.eye(n_strips) / dx
    rows = np.arange(n_w) // n_strips
    R = 0.05 * rng.standard_normal((n_strips, n_w)) * np.exp(-0.2 * rows)
    if same_input:
        LB = L
    else:
        LB = np.zeros((n_w, 3))
        LB[:n_strips] = rng.standard_normal((n_strips, 3)) / dx
        LB[n_strips:2 * n_strips] = 0.1 * rng.standard_normal((n_strips, 3))
    RB = rng.standard_normal((LB.shape[1], 12)) / np.sqrt(12)
    gen = StructuredGenerator(S1, L, R, LB, RB)
    C1 = 0.1 * rng.standard_normal((6, n_w)) * np.exp(-0.3 * rows)
    return dataclasses.replace(base, A1=gen.A(), B1=gen.B(), C1=C1), gen


VARIANTS = {"moments, L_B = L": {}, "moments, L_B != L": {"same_input": False},
            "sparse LU": {"uniform": False}}


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def _structural_targets(p):
    w2, modes = sla.eigh(p.Ks, p.Ms)
    return 1j * np.sqrt(w2), modes.astype(complex)


@pytest.mark.parametrize("variant", VARIANTS)
def test_shifted_solves_equal_dense_solves(variant):
    p, gen = structured_primitives(**VARIANTS[variant])
    assert gen.shifted_nilpotent == (variant != "sparse LU")
    A, n = gen.A(), gen.n
    rng = np.random.default_rng(3)
    X = rng.standard_normal((n, 4)) + 1j * rng.standard_normal((n, 4))
    proj = gen.projected(p.C1)
    U = 1.7
    # structural range (|lam| ~ 1..6 rad/s), a real shift and a strongly damped one
    for lam in (0.3 + 2j, 4.5j, -1.5, -2.0 + 1j):
        M = lam * np.eye(n) - U * A
        res = gen.resolvent(lam, U)
        Z = np.linalg.solve(M, gen.input_left)
        # solves of a matrix with condition ~1e2: LAPACK and the structured paths agree to
        # ~1e-14; 1e-12 leaves two digits for the Woodbury correction
        assert _rel(res.solve(X), np.linalg.solve(M, X)) <= 1e-12
        assert _rel(res.solve_h(X), np.linalg.solve(M.conj().T, X)) <= 1e-12
        assert _rel(res.input_columns(), Z) <= 1e-12
        P, dP = proj(lam, U)
        assert _rel(P, p.C1 @ Z) <= 1e-12
        assert _rel(dP, -p.C1 @ np.linalg.solve(M, Z)) <= 1e-12
        s, c = rng.standard_normal((Z.shape[1], 2)), rng.standard_normal((p.n_q, 2))
        assert _rel(proj.right([lam, lam], U, s), Z @ s) <= 1e-12
        assert _rel(proj.left([lam, lam], U, c), np.linalg.solve(M.conj().T, p.C1.conj().T @ c)) <= 1e-12
        G = lam / U * np.eye(n) - gen.sparse.toarray()
        assert _rel(gen.g_solve(lam / U, X), np.linalg.solve(G, X)) <= 1e-12
        assert _rel(gen.g_solve(lam / U, X, herm=True), np.linalg.solve(G.conj().T, X)) <= 1e-12


# A fine wake: 140 rows at rate 1/dx = 500 /m. The moments X N^j Y grow like 370^j and the
# doubling power N^128 like 500^128, both beyond the double range (1.8e308): the structured path
# must still use its moment and doubling sums (stored for N / s, exact power-of-two scaling),
# not hand every evaluation to the sparse LU or a dense eigen-solve.
FINE = dict(n_rows=140, n_strips=2, dx=0.002)


@pytest.mark.parametrize("same_input", (True, False))
def test_fine_wake_moments_stay_finite_and_equal_dense_solves(same_input):
    p, gen = structured_primitives(same_input=same_input, **FINE)
    nil = gen._nilpotent
    n_rows = FINE["n_rows"]
    assert gen.shifted_nilpotent and nil.n_inf == 1 / FINE["dx"]
    # the unscaled N^(p-1) and N^(2^7) have entries ||N||^139 ~ 1e375 and ||N||^128 ~ 1e345
    assert (n_rows - 1) * np.log10(nil.n_inf) > 309 and len(nil.powers) == 8
    assert 2 ** (len(nil.powers) - 1) * np.log10(nil.n_inf) > 309
    proj = gen.projected(p.C1)
    M = proj._moments[0]
    assert M.shape[0] == n_rows and np.all(np.isfinite(M))
    A, n = gen.A(), gen.n
    rng = np.random.default_rng(4)
    X = rng.standard_normal((n, 3)) + 1j * rng.standard_normal((n, 3))
    U = 1.7
    for lam in (0.3 + 2j, 4.5j, -1.5 + 0.5j):
        assert proj._H(lam / U) is not None                 # the moment sum, no LU hand-over
        M_ = lam * np.eye(n) - U * A
        Z = np.linalg.solve(M_, gen.input_left)
        P, dP = proj(lam, U)
        # condition of lam I - U A ~ 1e3 (140 rows, |t| ||N|| ~ 1): LAPACK and the moment sums
        # agree to ~1e-14; 1e-12 as for the coarse wake above
        assert _rel(P, p.C1 @ Z) <= 1e-12
        assert _rel(dP, -p.C1 @ np.linalg.solve(M_, Z)) <= 1e-12
        s, c = rng.standard_normal((Z.shape[1], 2)), rng.standard_normal((p.n_q, 2))
        assert _rel(proj.right([lam, lam], U, s), Z @ s) <= 1e-12
        assert _rel(proj.left([lam, lam], U, c), np.linalg.solve(M_.conj().T, p.C1.conj().T @ c)) <= 1e-12
        G = lam / U * np.eye(n) - gen.sparse.toarray()
        assert _rel(gen.g_solve(lam / U, X), np.linalg.solve(G, X)) <= 1e-12
        assert _rel(gen.g_solve(lam / U, X, herm=True), np.linalg.solve(G.conj().T, X)) <= 1e-12


def test_fine_wake_tracking_never_forms_the_dense_pencil(monkeypatch):
    p, gen = structured_primitives(**FINE)
    grid = np.linspace(0.3, 3.0, 6)
    ref = track_branches(p, grid, method="targeted")      # complex Schur form of the dense A1

    def no_dense(*a, **k):
        raise AssertionError("the structured path must not assemble the pencil or solve it densely")

    # neither the Newton seeds nor any step may fall back to the assembled (n_w-sized) pencil
    monkeypatch.setattr(tracking, "eig_dense", no_dense)
    monkeypatch.setattr(tracking, "assemble", no_dense)
    s = track_branches(p, grid, method="targeted", generator=gen)
    assert s.n_branches == ref.n_branches == p.n_q and np.array_equal(s.speeds, ref.speeds)
    ok = np.isfinite(ref.eigenvalues)
    assert np.array_equal(np.isfinite(s.eigenvalues), ok)
    # the same Newton iterations on Schur complements equal to ~1e-14 (as for the coarse wake)
    assert np.max(np.abs(s.eigenvalues[ok] - ref.eigenvalues[ok]) / np.abs(ref.eigenvalues[ok])) <= 1e-10
    assert s.max_residual() <= 1e-12


def test_products_and_norm_equal_dense():
    p, gen = structured_primitives(same_input=False)
    A = gen.A()
    x = np.random.default_rng(0).standard_normal((gen.n, 3)) + 0.5j
    # sums of O(n k) products: round-off ~1e-15 relative
    assert _rel(gen.matvec(x), A @ x) <= 1e-13
    assert _rel(gen.rmatvec(x), A.conj().T @ x) <= 1e-13
    assert abs(gen.norm_A() - np.linalg.norm(A)) <= 1e-13 * np.linalg.norm(A)


def test_sparse_lu_hand_over_gives_the_same_solves(monkeypatch):
    # with the amplification bound at zero every evaluation hands over to the sparse-LU path
    import analyses.structured as structured

    p, gen = structured_primitives()
    U, lam = 1.7, 0.3 + 2j
    proj = gen.projected(p.C1)
    P, dP = proj(lam, U)
    z = proj.right(lam, U, np.ones(N_STRIPS))
    monkeypatch.setattr(structured, "MOMENT_AMPLIFICATION_MAX", 0.0)
    proj_lu = gen.projected(p.C1)
    assert proj_lu._H(lam / U) is None
    P2, dP2 = proj_lu(lam, U)
    assert _rel(P2, P) <= 1e-12 and _rel(dP2, dP) <= 1e-12
    assert _rel(proj_lu.right(lam, U, np.ones(N_STRIPS)), z) <= 1e-12


def test_far_left_shift_keeps_a_small_backward_error():
    # |t| ||N|| = U/dx / |lam + U/dx| = 4: the doubling product would grow like 4^31 and is
    # handed to the sparse LU, and lam I - U A is so far from normal that Woodbury loses ~8
    # digits of the left vector (refined). The dense solve is no reference there; the backward
    # error of the returned solution is (backward-stable solve: ~1e-16)
    p, gen = structured_primitives()
    U, lam = 1.7, -0.75 * 1.7 / 0.3 + 0.01j
    proj = gen.projected(p.C1)
    s = np.ones((N_STRIPS, 1))
    z = proj.right(lam, U, s)
    M = lam * np.eye(gen.n) - U * gen.A()
    assert np.linalg.norm(M @ z - gen.input_left @ s) <= 1e-13 * np.linalg.norm(M) * np.linalg.norm(z)
    y = proj.left(lam, U, np.ones((p.n_q, 1)))
    assert np.linalg.norm(M.conj().T @ y - p.C1.sum(axis=0)[:, None]) <= 1e-13 * np.linalg.norm(M) * np.linalg.norm(y)


@pytest.mark.parametrize("variant", VARIANTS)
def test_schur_complement_equals_dense_and_its_finite_difference(variant):
    p, gen = structured_primitives(**VARIANTS[variant])
    st, dn = TargetedSolver(p, gen), TargetedSolver(p)
    U = 1.9
    for lam in (0.2 + 1.7j, -0.3 + 4.1j):
        T, dT = st.matrices(lam, U)
        Td, dTd = dn.matrices(lam, U)
        # the dense reference goes through a complex Schur form of A1 (backward stable, ~1e-14)
        assert _rel(T, Td) <= 1e-12 and _rel(dT, dTd) <= 1e-12
        h = 1e-4
        fd = (st.matrices(lam + h, U)[0] - st.matrices(lam - h, U)[0]) / (2 * h)
        # central difference: truncation h^2 |T'''| / 6 ~ 1e-9 relative, round-off eps/h ~ 1e-12
        assert _rel(fd, dT) <= 1e-7


def _aligned(a, b):
    # Eq. (22) leaves a common unit phase free (v -> a v, w -> a w): remove it before comparing
    ph = np.vdot(a[0], b[0]) / abs(np.vdot(a[0], b[0]))
    return a[0] * ph, a[1] * ph


@pytest.mark.parametrize("variant", VARIANTS)
def test_targeted_pairs_equal_dense_eig_of_the_assembled_pencil(variant):
    p, gen = structured_primitives(**VARIANTS[variant])
    targets, modes = _structural_targets(p)
    ts = TargetedSolver(p, gen)
    for U in (0.6, 1.9):
        t = ts.solve(U, targets, guesses=modes)
        pen = assemble(p, U)
        d = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.5)
        for j, lam in enumerate(t.eigenvalues):
            k = np.argmin(np.abs(d.eigenvalues - lam))
            # simple, well separated eigenvalues (condition ~10): both paths ~1e-14
            assert abs(lam - d.eigenvalues[k]) <= 1e-9 * abs(lam)
            v, w = _aligned((t.right[:, j], t.left[:, j]), (d.right[:, k], d.left[:, k]))
            assert np.linalg.norm(v - d.right[:, k]) <= 1e-9 * np.linalg.norm(d.right[:, k])
            assert np.linalg.norm(w - d.left[:, k]) <= 1e-9 * np.linalg.norm(d.left[:, k])
        # without displacement guesses (start vectors from the SVD of T(target)), from the dense
        # eigenvalues moved 0.1 % off: Newton must return the same eigenvalues
        near = d.eigenvalues[[np.argmin(np.abs(d.eigenvalues - lam)) for lam in t.eigenvalues]]
        t2 = ts.solve(U, near * (1 + 1e-3j))
        assert np.max(np.abs(t2.eigenvalues - near) / np.abs(near)) <= 1e-9
        # backward errors of converged pairs: round-off, O(eps)
        assert t.residuals.right <= 1e-14 and t.residuals.left <= 1e-14 and t.residuals.biorth <= 1e-12
        # the structured residuals have the definition of the assembled ones: on perturbed
        # pairs (residuals ~1e-3, far above round-off) both agree to round-off
        rng = np.random.default_rng(7)
        Vp = t.right + 1e-3 * rng.standard_normal(t.right.shape)
        Wp = t.left + 1e-3 * rng.standard_normal(t.left.shape)
        a, b = ts.pair_residuals(U, t.eigenvalues, Vp, Wp), residuals(pen.E, pen.L, t.eigenvalues, Vp, Wp)
        assert a.right > 1e-6
        for key in ("right", "left", "biorth", "biorth_abs"):
            assert abs(getattr(a, key) - getattr(b, key)) <= 1e-10 * getattr(b, key)


def test_structured_pencil_equals_assembled_pencil():
    p, gen = structured_primitives(same_input=False)
    pen_s = TargetedSolver(p, gen).pencil
    U = 1.3
    pen = assemble(p, U)
    rng = np.random.default_rng(5)
    V = rng.standard_normal((pen.E.shape[0], 3)) + 1j * rng.standard_normal((pen.E.shape[0], 3))
    assert np.array_equal(pen_s.E.toarray(), pen.E)
    # blockwise products and Frobenius norms: round-off only
    assert _rel(pen_s.L_times(U, V), pen.L @ V) <= 1e-13
    assert _rel(pen_s.Lh_times(U, V), pen.L.conj().T @ V) <= 1e-13
    assert abs(pen_s.norm_L(U) - np.linalg.norm(pen.L)) <= 1e-13 * np.linalg.norm(pen.L)
    assert abs(pen_s.norm_E - np.linalg.norm(pen.E)) <= 1e-13 * np.linalg.norm(pen.E)
    targets, modes = _structural_targets(p)
    t = TargetedSolver(p, gen).solve(U, targets, guesses=modes)
    dl = pen_s.dlambda_dspeed(U, t.eigenvalues, t.right, t.left)
    assert _rel(dl, dlambda_dspeed(p, U, t.eigenvalues, t.right, t.left)) <= 1e-12
    # and against a central difference of the eigenvalue in U (truncation ~h^2, 1e-7)
    h = 1e-4
    lp = TargetedSolver(p, gen).solve(U + h, t.eigenvalues, guesses=t.right[:p.n_q]).eigenvalues
    lm = TargetedSolver(p, gen).solve(U - h, t.eigenvalues, guesses=t.right[:p.n_q]).eigenvalues
    assert _rel((lp - lm) / (2 * h), dl) <= 1e-6


@pytest.mark.parametrize("variant", VARIANTS)
def test_flutter_speed_structured_equals_dense(variant, monkeypatch):
    p, gen = structured_primitives(**VARIANTS[variant])
    speeds = np.linspace(0.05, 4.0, 12)
    # reference: dense eig of the assembled pencil at every speed; for the other variants the
    # dense-wake targeted path (complex Schur form of the dense A1), to keep the file fast
    ref = flutter_analysis(p, speeds, method="dense" if variant == "moments, L_B = L" else "targeted")

    def no_dense(*a, **k):
        raise AssertionError("the structured path must not fall back to a dense eigen-solve")

    # seeds from the structural modes refined by Newton, never from the dense spectrum
    monkeypatch.setattr(tracking, "eig_dense", no_dense)
    s = flutter_analysis(p, speeds, method="targeted", generator=gen)
    assert ref.flutter_speed is not None and len(s.crossings) == len(ref.crossings)
    # both refine Newton on Re lam to xtol = 1e-13 from eigenvalues good to ~1e-14
    for a, b in zip(s.crossings, ref.crossings):
        assert abs(a.speed - b.speed) <= 1e-8 * b.speed
        assert abs(a.frequency - b.frequency) <= 1e-8 * abs(b.frequency)
    assert abs(s.flutter_speed - ref.flutter_speed) <= 1e-8 * ref.flutter_speed
    assert s.tracked.max_residual() <= 1e-12
    # static divergence through the structured lam = 0 solve equals the dense A1 solve
    assert np.allclose(divergence_speeds(p, gen), divergence_speeds(p), rtol=1e-10, atol=0)


def test_tracked_branches_equal_dense_schur_path():
    p, gen = structured_primitives()
    grid = np.linspace(0.3, 3.0, 8)
    a = track_branches(p, grid, method="targeted", generator=gen)
    b = track_branches(p, grid, method="targeted")
    assert np.array_equal(a.speeds, b.speeds)
    ok = np.isfinite(b.eigenvalues)
    assert np.array_equal(np.isfinite(a.eigenvalues), ok)
    # same Newton iterations on Schur complements equal to ~1e-14 (see above)
    assert np.max(np.abs(a.eigenvalues[ok] - b.eigenvalues[ok]) / np.abs(b.eigenvalues[ok])) <= 1e-10


def test_bad_generators_raise():
    p, gen = structured_primitives()
    q = dataclasses.replace(p, A1=p.A1 + 1e-3 * np.eye(p.n_w))
    with pytest.raises(AnalysisInputError, match="does not match"):
        TargetedSolver(q, gen)
    with pytest.raises(AnalysisInputError, match="left"):
        StructuredGenerator(gen.sparse, gen.left[:-1], gen.right, gen.input_left, gen.input_right)
    with pytest.raises(AnalysisInputError, match="input_right"):
        StructuredGenerator(gen.sparse, gen.left, gen.right, gen.input_left, gen.input_right.T)
    with pytest.raises(AnalysisInputError, match="method='targeted'"):
        track_branches(p, [0.5, 1.0], method="dense", generator=gen)
    with pytest.raises(AnalysisInputError, match="projection rows"):
        gen.projected(p.C1.T)
