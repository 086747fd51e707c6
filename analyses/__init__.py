"""analyses: generic descriptor and bifurcation mathematics (numpy/scipy only).

Descriptor pencils E x' = L x, eigen-normalization (Eq. 22), branch
tracking (Eq. 79), sensitivities (Eq. 37), continuation (Eq. 80), normal
forms (Eq. 81-82), shooting and Floquet (Eq. 50-52, 84). Knows nothing of
wings.
"""
from analyses.errors import AnalysisInputError

__all__ = ["AnalysisInputError"]
