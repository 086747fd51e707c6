"""analyses.eigen.bordered_newton: T(lam) = A - lam I, several targets at once, both inner products."""
import numpy as np
import pytest

from analyses.eigen import bordered_newton
from analyses.errors import AnalysisInputError

A = np.array([[2.0, 1.0, 0.0], [0.0, -1.0, 0.5], [0.3, 0.0, 4.0]])


def _evaluate(lam, X, idx):
    T = A[None] - lam[:, None, None] * np.eye(3)
    return T, np.einsum("mij,mj->mi", T, X), -X


@pytest.mark.parametrize("inner", ["dot", "sum"])
def test_converges_to_each_eigenvalue(inner):
    exact = np.sort(np.linalg.eigvals(A).real)
    X0 = np.linalg.eig(A)[1].T[np.argsort(np.linalg.eigvals(A).real)] + 0.05
    lam, X, ok = bordered_newton(_evaluate, exact + 0.1, X0, X0, inner=inner)
    assert ok.all()
    np.testing.assert_allclose(lam.real, exact, rtol=1e-12)
    np.testing.assert_allclose(np.sum(X0.conj() * X, axis=1), 1.0, atol=1e-12)


def test_reports_non_convergence_and_bad_inner():
    lam, _, ok = bordered_newton(_evaluate, [0.3], np.ones((1, 3)), np.ones((1, 3)), maxiter=1)
    assert not ok[0]
    with pytest.raises(AnalysisInputError):
        bordered_newton(_evaluate, [0.3], np.ones((1, 3)), np.ones((1, 3)), inner="x")
