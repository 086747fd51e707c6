"""The paper's offset slice of the branch study (Sec. IV B), as plain numbers.

Kept apart from :mod:`zfold_mbs.studies.branch_figures` so that the command
line can print them in its help without importing numpy.
"""
from __future__ import annotations

__all__ = ["DEFAULT_FOLDS_DEG", "DEFAULT_OFFSET"]

DEFAULT_OFFSET = -0.25
"""Structural-axis offset eps_A of the slice [-]."""
DEFAULT_FOLDS_DEG = (6.25, 12.5, 13.125)
"""Fold angles [deg] at which the paper reports the controlling branch H, L, H."""
