"""Errors of zfold_mbs: user input (exit 2 in the CLI) and internal computation failures (exit 3)."""

__all__ = ["InputError", "SolverError"]

class InputError(ValueError):
    """Invalid user input; the message is one line and names the file, key, option or value."""


class SolverError(RuntimeError):
    """A computation failed on valid input (Exudyn solver, eigen solve, ...).

    The message is one line saying what failed and where (step, time, parameter);
    ``partial`` holds what was computed up to the failure (or None).
    """

    def __init__(self, message: str, partial=None):
        super().__init__(message)
        self.partial = partial
