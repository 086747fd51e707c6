"""Crossing-resolution check of flutter results (validity of the wake transport, Eq. 73).

The linear UVLM moves the wake one row per step by a first-order lag per row
(Eq. 73), so a crossing is inside the aerodynamic model only with at least
``ROWS_PER_WAVELENGTH`` = 10 wake rows per shed wavelength 2 pi U / omega
(zfold_mbs.flutter.rule). This module states the check as a record that every
study's JSON carries, so a reader of a result sees how well its crossing is
resolved: rows per wavelength

    n = 2 pi U / (|omega| dx_w),  dx_w = wake_spacing * chord,

or, with V* = U / (b omega0), f* = omega / omega0 and b = c / 2,
n = pi V* / (f* wake_spacing).
"""
from __future__ import annotations

import math

from zfold_mbs.flutter.rule import ROWS_PER_WAVELENGTH  # the bound the flutter rule accepts a crossing with

__all__ = ["ROWS_PER_WAVELENGTH", "map_resolution", "rows_per_wavelength", "study_resolution"]


def rows_per_wavelength(speed: float, omega: float, wake_spacing: float, chord: float) -> float:
    """Wake rows per shed wavelength at speed [m/s] and frequency omega [rad/s] (inf at omega = 0)."""
    if omega == 0.0:
        return math.inf
    return 2.0 * math.pi * speed / (abs(omega) * wake_spacing * chord)


def study_resolution(card, branches, flutter_speed, flutter_frequency) -> dict:
    """The ``crossing_resolution`` record of a flutter study: rows per wavelength of the controlling
    crossing, whether it meets the bound, and the branches whose only crossing did not (excluded)."""
    rows = None
    if flutter_speed is not None and flutter_frequency is not None:
        rows = rows_per_wavelength(flutter_speed, flutter_frequency, card.grid.wake_spacing,
                                   card.components[0].chord)
    return {"rows_per_wavelength_required": ROWS_PER_WAVELENGTH,
            "controlling_rows_per_wavelength": rows,
            "controlling_resolved": None if rows is None else rows >= ROWS_PER_WAVELENGTH,
            "unresolved_branches": [b.label for b in branches if b.status == "unresolved"]}


def map_resolution(fmap, card) -> dict:
    """The ``crossing_resolution`` record of a flutter map: the least-resolved controlling crossing
    over the map and every point below the bound (n = pi V* / (f* wake_spacing))."""
    ws = card.grid.wake_spacing
    rows, low = [], []
    for p in fmap.points:
        if p.flutter_speed_vstar is None or not p.flutter_frequency_ratio:
            continue
        n = math.pi * p.flutter_speed_vstar / (p.flutter_frequency_ratio * ws)
        rows.append(n)
        if n < ROWS_PER_WAVELENGTH:
            low.append({"offset": p.offset, "fold_deg": p.fold_deg, "branch": p.controlling_branch,
                        "rows_per_wavelength": n})
    return {"rows_per_wavelength_required": ROWS_PER_WAVELENGTH,
            "min_rows_per_wavelength": min(rows) if rows else None,
            "under_resolved_points": low,
            "finite_points": len(rows), "points": len(fmap.points)}
