"""analyses: generic descriptor and bifurcation mathematics (numpy/scipy only).

Descriptor pencils E x' = L x, eigen-normalization (Eq. 22), branch
tracking (Eq. 79), sensitivities (Eq. 37), continuation (Eq. 80), normal
forms (Eq. 81-82), shooting and Floquet (Eq. 50-52, 84). Knows nothing of
wings.
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "AnalysisInputError": "analyses.errors",
    "StateBlocks": "analyses.descriptor",
    "Primitives": "analyses.descriptor",
    "Pencil": "analyses.descriptor",
    "assemble": "analyses.descriptor",
    "EigenResult": "analyses.eigen",
    "eig_dense": "analyses.eigen",
    "residuals": "analyses.eigen",
    "NeutralPoint": "analyses.flutter",
    "FlutterResult": "analyses.flutter",
    "flutter_analysis": "analyses.flutter",
    "vg_vf": "analyses.flutter",
    "root_locus": "analyses.flutter",
    "TrackedBranches": "analyses.tracking",
    "track_branches": "analyses.tracking",
    "Shares": "analyses.participation",
    "energy_shares": "analyses.participation",
    "eigenvalue_derivative": "analyses.sensitivity",
    "dlambda_dspeed": "analyses.sensitivity",
    "QuadraticChart": "analyses.chart",
    "fit_chart_set": "analyses.chart",
    "pencil_actions": "analyses.chart",
    "ContinuationSettings": "analyses.continuation",
    "continue_curve": "analyses.continuation",
    "newton_scaled": "analyses.continuation",
    "unfolding_singular_values": "analyses.continuation",
    "HopfNormalForm": "analyses.normal_form",
    "DoubleHopfNormalForm": "analyses.normal_form",
    "hopf_normal_form": "analyses.normal_form",
    "double_hopf_normal_form": "analyses.normal_form",
    "integrate_descriptor": "analyses.orbits",
    "reconstruct": "analyses.orbits",
    "reconstruction_errors": "analyses.orbits",
    "PeriodicOrbit": "analyses.shooting",
    "shoot_periodic": "analyses.shooting",
    "FloquetResult": "analyses.floquet",
    "floquet_from_monodromy": "analyses.floquet",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):  # PEP 562: imported on first use, so `import` stays light
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
