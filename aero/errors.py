"""Errors raised for invalid aerodynamic input."""

__all__ = ["AeroInputError"]


class AeroInputError(ValueError):
    """Invalid geometry or solver input; the message names the offending value."""
