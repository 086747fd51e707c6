"""Starting points of the double-Hopf curves: the controlling-branch switches of one slice (Sec. IV A).

A double-Hopf point of Eq. (38) with beta_L = beta_H = 0 at one V* is where
the two continued branches have the same neutral speed, V_L0* = V_H0*: a
switch of the controlling branch on a flutter-map slice. :func:`slice_switches`
runs the plain flutter study (``zfold_mbs.flutter.study``) at the folds of one
offset slice, labels L and H by neutral frequency (the lower-frequency one of
the two lowest-speed crossings is L, Sec. IV A; on the baseline card this
agrees with the continued labels of the flutter map around the valley), and
returns each sign change of V_L0* - V_H0* linearly interpolated in fold, with
the two branches' eigenvalues at the nearer fold as references for
``zfold_mbs.bifurcation.pairs``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from zfold_mbs.card import Card
from zfold_mbs.errors import InputError

__all__ = ["Seed", "slice_switches", "labelled_neutral"]


@dataclass(frozen=True)
class Seed:
    """Approximate double-Hopf point on a slice.

    offset : eps_A; fold : phi [rad]; vstar : V*; kind : 'H->L' or 'L->H' in increasing fold;
    reference : {'L', 'H'} -> eigenvalue [1/s] at the nearer slice fold and its neutral speed.
    """

    offset: float
    fold: float
    vstar: float
    kind: str
    reference: Mapping[str, complex]

    @property
    def x(self) -> np.ndarray:
        """(eps_A, phi [rad], V*)."""
        return np.array([self.offset, self.fold, self.vstar])


def labelled_neutral(card: Card, offset: float, fold_deg: float):
    """{'L', 'H'} -> (V_j0*, neutral eigenvalue) of the plain flutter study, or None if either is missing."""
    from zfold_mbs.flutter.study import flutter_study

    st = flutter_study(card.with_configuration(offset=offset, fold_deg=fold_deg))
    out = {}
    for b in ("L", "H"):
        try:
            br = st.branch(b)
        except InputError:
            return None
        if br.neutral_speed is None:
            return None
        out[b] = (st.vstar(br.neutral_speed), complex(st.result.neutral[br.branch].eigenvalue))
    return out


def slice_switches(card: Card, offset: float, folds_deg: Sequence[float]) -> list[Seed]:
    """Sign changes of V_L0* - V_H0* along the folds of one offset slice (module docstring)."""
    folds = [float(f) for f in folds_deg]
    if len(folds) < 2 or np.any(np.diff(folds) <= 0):
        raise InputError(f"folds: need at least two increasing fold angles, got {folds}")
    vals = [labelled_neutral(card, offset, f) for f in folds]
    seeds = []
    for (fa, a), (fb, b) in zip(zip(folds, vals), zip(folds[1:], vals[1:])):
        if a is None or b is None:
            continue
        ga, gb = a["L"][0] - a["H"][0], b["L"][0] - b["H"][0]
        if ga * gb >= 0:
            continue
        s = ga / (ga - gb)
        near = a if s < 0.5 else b
        fold = fa + s * (fb - fa)
        vstar = (1 - s) * a["H"][0] + s * b["H"][0]
        kind = "H->L" if ga > 0 else "L->H"
        seeds.append(Seed(float(offset), math.radians(fold), float(vstar), kind,
                          {k: v[1] for k, v in near.items()}))
    return seeds
