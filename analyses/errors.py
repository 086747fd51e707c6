"""Errors of the analyses: invalid input, and computations that fail on valid input."""

__all__ = ["AnalysisInputError", "AnalysisFailure"]


class AnalysisInputError(ValueError):
    """Invalid matrices, shapes or parameters; the message names the offending value."""


class AnalysisFailure(RuntimeError):
    """A computation failed on valid input (a solve that cannot proceed); one line saying what and where."""
