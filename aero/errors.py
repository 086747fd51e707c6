"""Errors raised for invalid aerodynamic input."""


class AeroInputError(ValueError):
    """Invalid geometry or solver input; the message names the offending value."""
