"""Newton shooting with a Poincare phase condition (Eq. 50) on the
Stuart-Landau limit cycle, whose radius and period are analytic
(see _stuart_landau.py)."""
import numpy as np
import pytest

from analyses.errors import AnalysisInputError
from analyses.orbits import real_field
from analyses.shooting import shoot_periodic
import _stuart_landau as sl  # fixture module beside the tests (rootdir import mode)

# Integration at rtol 1e-12 / atol 1e-14 over one period (DOP853) puts the
# flow error near 1e-12; Newton converges quadratically to that floor, so
# radius and period are good to ~1e-11, inside the 1e-9 target.
TOL = 1e-9


@pytest.mark.parametrize("jac", [sl.planar_jac, None], ids=["analytic", "central-fd"])
def test_planar_limit_cycle(jac):
    orbit = shoot_periodic(sl.planar, [1.2 * sl.R_STAR, 0.1], 0.9 * sl.PERIOD, jac)
    assert orbit.converged
    assert abs(np.linalg.norm(orbit.x0) - sl.R_STAR) < TOL
    assert abs(orbit.period - sl.PERIOD) < TOL
    assert orbit.residual < 1e-10
    assert orbit.closure < 1e-10          # independent re-integration closes too
    # the initial guess lies on the section, so x0 stays on it: n.(x0 - guess) = 0
    f0 = sl.planar(np.array([1.2 * sl.R_STAR, 0.1]))
    assert abs(f0 @ (orbit.x0 - [1.2 * sl.R_STAR, 0.1])) < 1e-12 * np.linalg.norm(f0)


def test_complex_field_in_real_form():
    f = real_field(lambda z: (sl.A + 1j * sl.W) * z + sl.LC * z * np.abs(z) ** 2)
    orbit = shoot_periodic(f, [0.7 * sl.R_STAR, -0.2], 1.15 * sl.PERIOD)
    assert abs(np.linalg.norm(orbit.x0) - sl.R_STAR) < TOL
    assert abs(orbit.period - sl.PERIOD) < TOL


def test_embedded_limit_cycle():
    guess = sl.P @ np.array([0.9 * sl.R_STAR, 0.3, 0.2])
    orbit = shoot_periodic(sl.embedded, guess, 1.1 * sl.PERIOD, sl.embedded_jac)
    x = sl.P_INV @ orbit.x0
    assert abs(np.hypot(x[0], x[1]) - sl.R_STAR) < TOL
    assert abs(x[2]) < TOL                   # the stable state vanishes on the cycle
    assert abs(orbit.period - sl.PERIOD) < TOL


def test_bad_input_raises():
    with pytest.raises(AnalysisInputError, match="period0"):
        shoot_periodic(sl.planar, [1.0, 0.0], -1.0)
    with pytest.raises(AnalysisInputError, match="equilibrium"):
        shoot_periodic(sl.planar, [0.0, 0.0], 1.0)
