"""User-facing input errors of zfold_mbs (model cards, CLI options)."""

__all__ = ["InputError"]


class InputError(ValueError):
    """Invalid user input; the message is one line and names the key or value."""
