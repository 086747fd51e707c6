"""aero: unsteady vortex-lattice aerodynamics (numpy/scipy only).

Lattice geometry, Biot-Savart kernels, steady and time-marching UVLM, the
speed-scaled continuous-time linear realization (paper Eq. 14, 19, 71-75)
and balanced wake reduction (Eq. 26, 29, 35, 78). Knows nothing of Exudyn
or of folding: a surface is a material chart that the caller places.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "AeroInputError": "aero.errors",
    "Surface": "aero.lattice",
    "Lattice": "aero.lattice",
    "Stations": "aero.lattice",
    "build_lattice": "aero.lattice",
    "flat_chart": "aero.lattice",
    "SteadyResult": "aero.steady",
    "solve_steady": "aero.steady",
    "WakeSettings": "aero.linear",
    "LinearUVLM": "aero.linear",
    "build_linear": "aero.linear",
    "UnsteadySettings": "aero.unsteady",
    "UnsteadyUVLM": "aero.unsteady",
    "theodorsen": "aero.theory",
    "wagner_jones": "aero.theory",
    "wagner_exact": "aero.theory",
    "BalancedWake": "aero.reduction",
    "CommonWakeBasis": "aero.reduction",
    "reduce_wake": "aero.reduction",
    "common_basis": "aero.reduction",
    "transfer": "aero.reduction",
    "frf_error": "aero.reduction",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):  # PEP 562: imported on first use, so `import` stays light
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
