"""aero: unsteady vortex-lattice aerodynamics (numpy/scipy only).

Lattice geometry, Biot-Savart kernels, steady and time-marching UVLM, the
speed-scaled continuous-time linear realization (paper Eq. 14, 19, 71-75)
and balanced wake reduction (Eq. 26, 29, 35, 78). Knows nothing of Exudyn
or of folding: a surface is a material chart that the caller places.
"""
from aero.errors import AeroInputError

__all__ = ["AeroInputError"]
