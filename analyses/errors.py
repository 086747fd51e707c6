"""Errors raised for invalid analysis input."""

__all__ = ["AnalysisInputError"]


class AnalysisInputError(ValueError):
    """Invalid matrices, shapes or parameters; the message names the offending value."""
