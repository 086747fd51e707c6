"""zfold_mbs: the Exudyn plugin for folding-wing aeroelasticity.

Model cards, structure builder, linearization, attachment map, UVLM force
element, simulation, the Z-fold studies and the command line (`zfold`).
Depends on `aero` and `analyses`; they never depend on it.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {  # module -> the public names re-exported here
    "zfold_mbs.errors": ("InputError", "SolverError"),
    "zfold_mbs.card": ("Card", "load_card", "parse_card"),
    "zfold_mbs.structure.builder": ("Structure", "build_structure"),
    "zfold_mbs.structure.linearize": ("linearize",),
    "zfold_mbs.structure.basis": ("StructuralModel", "structural_model"),
    "zfold_mbs.coupling.primitives": ("CoupledModel", "coupled_model"),
    "zfold_mbs.coupling.card_wing": ("card_attachment",),
    "zfold_mbs.flutter.study": ("FlutterStudy", "flutter_study"),
    "zfold_mbs.flutter.rule": ("crossing_rule",),
    "zfold_mbs.simulation.run": ("RunSettings", "Simulation", "SimulationResult", "simulate"),
    "zfold_mbs.simulation.manoeuvre": ("FoldSchedule", "InitialState"),
    "zfold_mbs.studies.flutter_map": ("FlutterMap", "flutter_map"),
    "zfold_mbs.bifurcation.resonant": ("ResonantPoint", "resonant_point"),
    "zfold_mbs.plugin": ("LiftingSurface", "SurfaceAttachment", "attach_surfaces", "linear_model"),
    "zfold_mbs.structure.restoring": ("RestoringForce", "restoring_force"),
    "zfold_mbs.nonlinear.study": ("NormalFormStudy", "normal_form_study"),
    "zfold_mbs.studies.engine": ("Engine",),
    "zfold_mbs.studies.sweep": ("Sweep", "Vary", "run_sweep"),
    "zfold_mbs.cards": ("find_card", "shipped_cards"),
}
_MODULE_OF = {name: mod for mod, names in _EXPORTS.items() for name in names}
__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):  # PEP 562: imported on first use, so `import` stays light
    if name in _MODULE_OF:
        return getattr(importlib.import_module(_MODULE_OF[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
