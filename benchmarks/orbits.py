"""Timings of the periodic-orbit study (``zfold orbits``) on the baseline card.

Run:  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/orbits.py

Prints the time of each stage of ``zfold_mbs.nonlinear.orbits.wing_orbits_study``
(Eq. 51 analogue point and normal form, shooting + Floquet, the 26-state 50-period
check, the hinge sweep) and of one shooting of each orbit alone.
"""
from __future__ import annotations

import time
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.nonlinear.orbits import wing_orbits, wing_orbits_study


def main() -> None:
    card = load_card(Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml")
    study = wing_orbits_study(card)
    for k, v in study.timings.items():
        print(f"{k:24s} {v:8.2f} s")
    t = time.perf_counter()
    wing_orbits(study.wnf)
    print(f"{'both orbits again':24s} {time.perf_counter() - t:8.2f} s")


if __name__ == "__main__":
    main()
