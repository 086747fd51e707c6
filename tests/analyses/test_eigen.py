"""Eigenpairs normalized by Eq. (22): residuals, clusters, gauge (Eq. 79), dense vs targeted."""
import numpy as np
import pytest

from _descriptor_models import random_primitives, section_characteristic, section_primitives
from analyses.descriptor import assemble
from analyses.eigen import TargetedSolver, eig_dense, phase_gauge
from analyses.errors import AnalysisInputError


@pytest.mark.parametrize("method", ["standard", "qz"])
def test_dense_pairs_satisfy_eq22(method):
    p = random_primitives(1)
    for U in (0.3, 1.9, 3.5):
        pen = assemble(p, U)
        r = eig_dense(pen.E, pen.L, method=method, select=lambda lam: lam.imag > 0.5)
        # backward errors of a backward-stable LAPACK solve: O(n eps) ~ 1e-14
        assert r.residuals.right < 1e-12 and r.residuals.left < 1e-12
        assert r.residuals.biorth < 1e-10
        assert np.allclose(np.sum(np.conj(r.left) * (pen.E @ r.right), axis=0), 1.0, atol=1e-12)


def test_standard_and_qz_agree():
    p = random_primitives(1)
    pen = assemble(p, 2.2)
    sel = lambda lam: lam.imag > 0.5  # noqa: E731
    a, b = eig_dense(pen.E, pen.L, method="standard", select=sel), eig_dense(pen.E, pen.L, method="qz", select=sel)
    ia, ib = np.argsort(a.eigenvalues.imag), np.argsort(b.eigenvalues.imag)
    # structural eigenvalues are well conditioned (cond ~ ||w|| ||v|| ~ 10): 1e-11 relative
    assert np.max(np.abs(a.eigenvalues[ia] - b.eigenvalues[ib])) <= 1e-11 * np.abs(a.eigenvalues).max()


def test_repeated_wake_eigenvalue_is_biorthonormalized_as_a_cluster():
    # at U = 0 the wake block of L vanishes: lam = 0 with multiplicity n_w (semisimple);
    # individual scaling cannot give W^H E V = I there, the cluster step must
    p = random_primitives(0)
    pen = assemble(p, 0.0)
    r = eig_dense(pen.E, pen.L)
    assert np.sum(np.abs(r.eigenvalues) < 1e-12) == p.n_w
    assert r.residuals.biorth < 1e-10


def test_section_eigenvalues_are_roots_of_the_hand_built_quartic():
    # independent: det(lam^2 M + lam C + K) expanded by hand, roots by numpy.roots
    p = section_primitives()
    d = section_characteristic()
    for U in (0.7, 2.0, 3.1):
        pen = assemble(p, U)
        lam = np.sort_complex(eig_dense(pen.E, pen.L).eigenvalues)
        ref = np.sort_complex(np.roots([c(U) for c in d[::-1]]))
        # numpy.roots on a quartic with O(1) roots: ~1e-13
        assert np.max(np.abs(lam - ref)) <= 1e-11


def test_phase_gauge_eq79():
    p = random_primitives(1)
    pen0, pen1 = assemble(p, 1.0), assemble(p, 1.01)
    sel = lambda lam: (lam.imag > 0.5) & (lam.imag < 6.5) & (lam.real > -1)  # noqa: E731
    a, b = eig_dense(pen0.E, pen0.L, select=sel), eig_dense(pen1.E, pen1.L, select=sel)
    ia, ib = np.argsort(a.eigenvalues.imag), np.argsort(b.eigenvalues.imag)
    rng = np.random.default_rng(0)
    ph = np.exp(1j * rng.uniform(0, 2 * np.pi, ib.size))
    v, w = phase_gauge(pen1.E, a.right[:, ia], a.left[:, ia], b.right[:, ib] * ph, b.left[:, ib] * ph)
    s = np.sum(np.conj(a.left[:, ia]) * (pen1.E @ v), axis=0)
    assert np.max(np.abs(s.imag)) <= 1e-13 and np.all(s.real > 0)
    assert np.allclose(np.sum(np.conj(w) * (pen1.E @ v), axis=0), 1.0, atol=1e-12)


@pytest.mark.parametrize("U", [0.4, 1.95, 3.3])
def test_targeted_agrees_with_dense(U):
    p = random_primitives(1)
    pen = assemble(p, U)
    # every oscillatory pair, structural and wake
    d = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.5)
    assert len(d) >= p.n_q
    ts = TargetedSolver(p)
    # start 0.1 % away (closer than any two eigenvalues here): Newton must return the same pair
    t = ts.solve(U, d.eigenvalues * (1 + 1e-3j))
    assert np.max(np.abs(t.eigenvalues - d.eigenvalues) / np.abs(d.eigenvalues)) <= 1e-9
    # pairs agree up to the common phase that Eq. (22) leaves free
    v, w = phase_gauge(pen.E, d.right, d.left, t.right, t.left)
    assert np.max(np.linalg.norm(v - d.right, axis=0)) <= 1e-9
    assert np.max(np.linalg.norm(w - d.left, axis=0) / np.linalg.norm(d.left, axis=0)) <= 1e-9
    assert t.residuals.max() < 1e-12


def test_targeted_without_wake_and_bad_input():
    p = section_primitives()
    pen = assemble(p, 2.0)
    d = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0)
    t = TargetedSolver(p).solve(2.0, d.eigenvalues + 0.05)
    assert np.max(np.abs(t.eigenvalues - d.eigenvalues)) <= 1e-12
    with pytest.raises(AnalysisInputError, match="must be equal square"):
        eig_dense(np.eye(3), np.eye(4))


def test_singular_E_uses_qz_and_drops_infinite_eigenvalues():
    # E = diag(1, 1, 0): one algebraic constraint, two finite eigenvalues; 'auto' must
    # detect the singular E (LAPACK condition estimate) and use QZ
    rng = np.random.default_rng(4)
    L = rng.standard_normal((3, 3))
    E = np.diag([1.0, 1.0, 0.0])
    r = eig_dense(E, L)
    assert len(r) == 2
    # independent: finite eigenvalues are those of the Schur complement of the constraint
    S = L[:2, :2] - np.outer(L[:2, 2], L[2, :2]) / L[2, 2]
    ref = np.linalg.eigvals(S)
    assert np.max(np.min(np.abs(r.eigenvalues[:, None] - ref[None, :]), axis=1)) <= 1e-12
    assert r.residuals.right < 1e-13 and r.residuals.biorth < 1e-12


def test_schur_complement_derivative_matches_central_difference():
    # T(lam) is analytic in lam: a complex central difference is O(h^2) accurate
    p = random_primitives(1)
    ts = TargetedSolver(p)
    lam, U, h = 0.3 + 2.1j, 1.7, 1e-5
    T, dT = ts.matrices(lam, U)
    fd = (ts.matrices(lam + h, U)[0] - ts.matrices(lam - h, U)[0]) / (2 * h)
    assert np.max(np.abs(dT - fd)) <= 1e-7 * np.abs(dT).max()
    pen = assemble(p, U)
    d = eig_dense(pen.E, pen.L, select=lambda l: (l.imag > 0.5) & (l.real > -0.6))
    assert len(d) >= 4
    for j in range(len(d)):
        Tn, _ = ts.matrices(d.eigenvalues[j], U)
        x = d.right[pen.blocks.slice("q"), j]
        # the q-part of every descriptor eigenvector is a null vector of T(lam)
        assert np.linalg.norm(Tn @ x) <= 1e-12 * np.linalg.norm(Tn) * np.linalg.norm(x)


def test_targeted_with_complex_projected_wake():
    # a complex Petrov-Galerkin wake basis (Eq. 35) makes A1r complex: the complex Schur branch
    from analyses.descriptor import project_wake
    p = random_primitives(1)
    rng = np.random.default_rng(8)
    V = np.eye(p.n_w) + 0.1 * (rng.standard_normal((p.n_w, p.n_w)) + 1j * rng.standard_normal((p.n_w, p.n_w)))
    pr = project_wake(p, V, np.linalg.inv(V).conj().T)
    assert np.iscomplexobj(pr.A1)
    U = 1.9
    pen = assemble(pr, U)
    d = eig_dense(pen.E, pen.L, select=lambda lam: (lam.imag > 0.5) & (lam.real > -0.6))
    t = TargetedSolver(pr).solve(U, d.eigenvalues * (1 + 1e-3j))
    assert np.max(np.abs(t.eigenvalues - d.eigenvalues) / np.abs(d.eigenvalues)) <= 1e-9
    assert t.residuals.max() < 1e-12


def test_dense_solver_with_kept_factor_is_eig_dense_bit_for_bit():
    # DenseEigenSolver keeps the LU of E and the LAPACK setup across speeds; the pairs and
    # residuals must be exactly those of eig_dense (same LU, driver, layout, normalization)
    from analyses.descriptor import PencilFamily, speed_derivative
    from analyses.eigen import DenseEigenSolver

    p = random_primitives(1)
    fam = PencilFamily(p)
    solver = DenseEigenSolver(fam.pencil(0.0).E)
    sels = (None, lambda lam: lam.imag > 0.5, lambda lam: np.argsort(np.abs(lam - 2j))[:5])
    for U in (0.0, 0.3, 1.9, 3.5):
        pen, fpen = assemble(p, U), fam.pencil(U)
        assert np.array_equal(pen.E, fpen.E) and np.array_equal(pen.L, fpen.L)
        for a, b in zip(speed_derivative(p, U), fam.speed_derivative(U)):
            assert np.array_equal(a, b)
        for sel in sels:
            a, b = eig_dense(pen.E, pen.L, select=sel), solver.solve(pen.L, select=sel)
            assert np.array_equal(a.eigenvalues, b.eigenvalues)
            assert np.array_equal(a.right, b.right) and np.array_equal(a.left, b.left)
            assert a.residuals == b.residuals
    # a real spectrum (scipy returns real vectors) and a singular E (QZ path) alike
    rng = np.random.default_rng(3)
    X = rng.standard_normal((5, 5))
    E = np.eye(5) + 0.1 * rng.standard_normal((5, 5))
    L = E @ X @ np.diag([1.0, 2.0, 3.0, 4.0, 5.0]) @ np.linalg.inv(X)
    E0 = np.diag([1.0, 1.0, 1.0, 1.0, 0.0])
    for E_, L_ in ((E, L), (E0, L)):
        a, b = eig_dense(E_, L_), DenseEigenSolver(E_).solve(L_)
        assert np.array_equal(a.eigenvalues, b.eigenvalues)
        assert np.array_equal(a.right, b.right) and np.array_equal(a.left, b.left)
