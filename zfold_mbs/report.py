"""What a study stage produces: machine-readable results and a report fragment.

``StageOutput`` is the one shape every ``zfold reproduce`` stage returns
(``zfold_mbs.app.pipeline`` caches it, ``zfold_mbs.app.reproduce`` lists the
stages); it lives in the core so that the study rooms can build it without
importing the application.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["StageOutput"]


@dataclass(frozen=True)
class StageOutput:
    """What a stage produced: machine-readable results and a report fragment."""

    results: dict[str, Any]
    markdown: str
    figures: tuple[str, ...] = ()
