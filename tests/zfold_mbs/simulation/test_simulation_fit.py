"""Matrix-pencil fit (zfold_mbs.simulation.response_fit) on synthetic signals with known exponents."""
import numpy as np
import pytest

from zfold_mbs.errors import InputError
from zfold_mbs.simulation.response_fit import matrix_pencil


def test_matrix_pencil_recovers_two_damped_sinusoids_and_an_offset():
    # exact exponential data: the fit is exact up to round-off (SVD of a 200 x 201 Hankel)
    t = np.arange(400) * 0.01
    s1, s2 = -0.3 + 9.0j, 0.5 + 6.5j
    y = 0.7 * np.exp(s1.real * t) * np.cos(s1.imag * t + 0.2) + 0.1 * np.exp(s2.real * t) * np.sin(s2.imag * t) + 0.05
    fit = matrix_pencil(t, y, order=5)
    assert abs(fit.nearest(s1) - s1) < 1e-7
    assert abs(fit.nearest(s2) - s2) < 1e-7
    assert abs(fit.dominant() - s1) < 1e-7
    assert fit.residual < 1e-9
    # a spurious tiny component is ignored by nearest(): over-order the fit of a clean signal
    fit = matrix_pencil(t, y + 1e-9 * np.random.default_rng(0).standard_normal(t.size), order=9)
    assert abs(fit.nearest(s2) - s2) < 1e-4


def test_matrix_pencil_bad_input():
    with pytest.raises(InputError, match="samples"):
        matrix_pencil(np.arange(5.0), np.ones(5), order=4)
    with pytest.raises(InputError, match="uniformly"):
        matrix_pencil(np.r_[np.arange(20.0), 25.0], np.ones(21), order=2)
