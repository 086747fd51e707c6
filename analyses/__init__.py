"""analyses: generic descriptor and bifurcation mathematics (numpy/scipy only).

Descriptor pencils E x' = L x, eigen-normalization (Eq. 22), branch
tracking (Eq. 79), sensitivities (Eq. 37), continuation (Eq. 80), normal
forms (Eq. 81-82), shooting and Floquet (Eq. 50-52, 84). Knows nothing of
wings.
"""
from __future__ import annotations

import importlib

_EXPORTS = {  # module -> the public names re-exported here
    "analyses.errors": ("AnalysisInputError", "AnalysisFailure"),
    "analyses.descriptor": ("StateBlocks", "Primitives", "Pencil", "assemble"),
    "analyses.eigen": ("EigenResult", "eig_dense", "residuals"),
    "analyses.flutter": ("NeutralPoint", "FlutterResult", "CrossingRule", "first_crossings", "name_low_high",
                         "flutter_analysis", "vg_vf", "root_locus"),
    "analyses.tracking": ("TrackedBranches", "track_branches"),
    "analyses.participation": ("Shares", "energy_shares"),
    "analyses.sensitivity": ("eigenvalue_derivative", "dlambda_dspeed"),
    "analyses.chart": ("QuadraticChart", "fit_chart_set", "pencil_actions"),
    "analyses.continuation": ("ContinuationSettings", "continue_curve", "newton_scaled", "unfolding_singular_values"),
    "analyses.normal_form": ("HopfNormalForm", "DoubleHopfNormalForm", "hopf_normal_form", "double_hopf_normal_form"),
    "analyses.orbits": ("integrate_descriptor", "reconstruct", "reconstruction_errors"),
    "analyses.shooting": ("PeriodicOrbit", "shoot_periodic"),
    "analyses.floquet": ("FloquetResult", "floquet_from_monodromy"),
}
_MODULE_OF = {name: mod for mod, names in _EXPORTS.items() for name in names}
__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):  # PEP 562: imported on first use, so `import` stays light
    if name in _MODULE_OF:
        return getattr(importlib.import_module(_MODULE_OF[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
