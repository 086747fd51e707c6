"""zfold_mbs: the Exudyn plugin for folding-wing aeroelasticity.

Model cards, structure builder, linearization, attachment map, UVLM force
element, simulation, the Z-fold studies and the command line (`zfold`).
Depends on `aero` and `analyses`; they never depend on it.
"""
from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "InputError": "zfold_mbs.errors",
    "Card": "zfold_mbs.card",
    "load_card": "zfold_mbs.card",
    "parse_card": "zfold_mbs.card",
    "Structure": "zfold_mbs.structure.builder",
    "build_structure": "zfold_mbs.structure.builder",
    "linearize": "zfold_mbs.structure.linearize",
    "StructuralModel": "zfold_mbs.structure.basis",
    "structural_model": "zfold_mbs.structure.basis",
    "attach": "zfold_mbs.coupling.attachment",
    "CoupledModel": "zfold_mbs.coupling.primitives",
    "coupled_model": "zfold_mbs.coupling.primitives",
    "FlutterStudy": "zfold_mbs.flutter.study",
    "flutter_study": "zfold_mbs.flutter.study",
    "RunSettings": "zfold_mbs.simulation.run",
    "Simulation": "zfold_mbs.simulation.run",
    "SimulationResult": "zfold_mbs.simulation.run",
    "simulate": "zfold_mbs.simulation.run",
    "FoldSchedule": "zfold_mbs.simulation.manoeuvre",
    "InitialState": "zfold_mbs.simulation.manoeuvre",
    "FlutterMap": "zfold_mbs.studies.flutter_map",
    "flutter_map": "zfold_mbs.studies.flutter_map",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):  # PEP 562: imported on first use, so `import` stays light
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
