"""Errors raised for invalid analysis input."""


class AnalysisInputError(ValueError):
    """Invalid matrices, shapes or parameters; the message names the offending value."""
