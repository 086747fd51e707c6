"""Matplotlib figures through the object API: the user's backend is never switched.

Every figure of the package is a :class:`matplotlib.figure.Figure` made here,
not through ``pyplot``, so importing or calling ``zfold_mbs`` never changes
the backend of a user's session (a notebook keeps its inline backend) and no
figure is left registered with ``pyplot``. Save with
:func:`zfold_mbs.io.save_figure`; in a notebook a returned ``Figure`` displays
itself. Matplotlib is imported lazily (the command line stays light).
"""
from __future__ import annotations

from typing import Any

__all__ = ["new_figure", "subplots"]


def new_figure(figsize: tuple[float, float] = (6.4, 4.8), **kw: Any):
    """A new :class:`matplotlib.figure.Figure` of `figsize` [inch], not registered with pyplot."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, **kw)


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float] = (6.4, 4.8), **kw: Any):
    """``(fig, axes)`` like ``pyplot.subplots`` (same keywords: sharex, sharey, squeeze, ...)."""
    fig = new_figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)
