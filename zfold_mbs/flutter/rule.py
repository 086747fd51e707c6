"""The wing's flutter rule: which sign changes of Re lam are crossings, and which branches are L and H (Eq. 31, Sec. IV A).

One definition, used by ``zfold flutter`` (``zfold_mbs.flutter.study``), the
flutter map and the calibration (``zfold_mbs.studies.flutter_map``), the branch
figures and the verification. The generic parts live in ``analyses.flutter``
(:class:`~analyses.flutter.CrossingRule`, :func:`~analyses.flutter.first_crossings`,
:func:`~analyses.flutter.name_low_high`); this module sets the wing's values:

* **Inert branches** (``INERT_DAMPING`` = 1e-9, ``analyses.flutter``). A branch whose damping ratio
  |Re lam| / |lam| stays below 1e-9 over the whole sweep has neither
  aerodynamic nor structural damping: on a flat wing with zero structural
  damping the in-plane vectors (IP) produce no normal wash (Eq. 13), so their
  Re lam is round-off (~1e-13 |lam|) and its sign flips are not crossings.
  A bracket is accepted only if one end lies above that floor.
* **Wake resolution** (``ROWS_PER_WAVELENGTH`` = 10). The linear UVLM
  transports wake rows by the first-order lag of Eq. (73), 1 / (1 + s dx_w / U)
  per row instead of the exact delay exp(-s dx_w / U). A crossing with fewer
  than 10 rows of length dx_w = wake_spacing x chord per shed wavelength
  2 pi U / omega (phase per row above 0.63 rad, per-row transfer off by more
  than 15 %) is outside the validity of the aerodynamic model: 'unresolved',
  excluded from the envelope. The test is made on the bracket ends before the
  Newton refinement (25 % frequency slack), so a full structural basis with
  hundreds of high-frequency branches does not refine them.
* **Divergence** (``DIVERGENCE_FREQ_RATIO`` = 1e-6). A neutral root with
  |Im lam| <= 1e-6 omega0 (1e-8 rad/s without a reference frequency) is a real
  root through zero: static divergence, never a flutter crossing.
* **L and H**: of the crossing branches the two with the lowest neutral speeds,
  L the lower neutral frequency; with one crossing its partner is the
  non-inert branch with the largest damping ratio max Re lam / |lam| over the
  sweep, compared with it at the crossing's neutral speed (tracked |Im lam|
  interpolated). The flutter map names L and H this way once, at its reference
  configuration, and then continues them by ancestor overlap.

Public API
----------
INERT_DAMPING, ROWS_PER_WAVELENGTH, DIVERGENCE_FREQ_RATIO
crossing_rule(card) -> analyses.flutter.CrossingRule
crossings(prims, tracked, card, stepper=None, generator=None) -> (neutral, status)
name_branches(neutral, tracked, status) -> {'L': j, 'H': k}
"""
from __future__ import annotations

from typing import Mapping

from analyses.descriptor import Primitives
from analyses.flutter import INERT_DAMPING, CrossingRule, NeutralPoint, first_crossings, label_low_high
from analyses.tracking import Stepper, TrackedBranches
from zfold_mbs.card import Card

__all__ = ["DIVERGENCE_FREQ_RATIO", "INERT_DAMPING", "ROWS_PER_WAVELENGTH", "crossing_rule", "crossings",
           "name_branches"]

ROWS_PER_WAVELENGTH = 10.0
DIVERGENCE_FREQ_RATIO = 1e-6  # |Im lam| / omega0 at neutrality at or below this: a real root (divergence)


def crossing_rule(card: Card) -> CrossingRule:
    """The wing's :class:`~analyses.flutter.CrossingRule` for `card` (module docstring)."""
    w0 = card.model.omega0
    return CrossingRule(inert_damping=INERT_DAMPING,
                        divergence_frequency=1e-8 if w0 is None else DIVERGENCE_FREQ_RATIO * w0,
                        row_length=card.grid.wake_spacing * card.components[0].chord,
                        rows_per_wavelength=ROWS_PER_WAVELENGTH)


def crossings(prims: Primitives, tracked: TrackedBranches, card: Card, *, stepper: Stepper | None = None,
              generator=None) -> tuple[dict[int, NeutralPoint], dict[int, str]]:
    """(neutral, status) of every tracked branch under the card's rule (``analyses.flutter.first_crossings``)."""
    return first_crossings(prims, tracked, crossing_rule(card), stepper=stepper, generator=generator)


def name_branches(neutral: Mapping[int, NeutralPoint], tracked: TrackedBranches,
                  status: Mapping[int, str]) -> dict[str, int]:
    """L/H labels (module docstring): ``analyses.flutter.label_low_high`` with the damping-ratio
    closeness and the inert branches excluded from partnership."""
    return label_low_high(neutral, tracked, exclude={j for j, s in status.items() if s == "inert"},
                          closeness="damping_ratio")
