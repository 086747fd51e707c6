"""zfold_mbs: the Exudyn plugin for folding-wing aeroelasticity.

Model cards, structure builder, linearization, attachment map, UVLM force
element, simulation, the Z-fold studies and the command line (`zfold`).
Depends on `aero` and `analyses`; they never depend on it.
"""
__version__ = "0.1.0"
