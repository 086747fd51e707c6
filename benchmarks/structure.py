"""Build, linearize and reduce the Exudyn structure: wall times for 3 x 8 and 3 x 16 elements.

Usage: OMP_NUM_THREADS=1 python benchmarks/structure.py [--repeat N]
Prints the median over N repetitions (component-local vectors are cached after
the first model, so "reduce" is the projection cost of a fold sweep).
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from zfold_mbs.structure.basis import component_modes, structural_model
from zfold_mbs.card import load_card
from zfold_mbs.structure.linearize import linearize
from zfold_mbs.structure.builder import build_structure

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def _time(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return statistics.median(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    card = load_card(CARD).with_configuration(fold_deg=30.0)
    print(f"{'grid':>7} {'n_ode2':>7} {'build [s]':>10} {'linearize [s]':>14} {'basis 1st [s]':>14} {'model [s]':>10}")
    for ne in (8, 16):
        st = build_structure(card, n_elements=ne)
        t_build = _time(lambda: build_structure(card, n_elements=ne), args.repeat)
        t_lin = _time(lambda: linearize(st), args.repeat)
        component_modes.cache_clear()
        t0 = time.perf_counter()
        structural_model(card, n_elements=ne)
        t_first = time.perf_counter() - t0
        t_model = _time(lambda: structural_model(card, n_elements=ne), args.repeat)
        print(f"{'3x' + str(ne):>7} {st.n_ode2:7d} {t_build:10.4f} {t_lin:14.4f} {t_first:14.4f} {t_model:10.4f}")


if __name__ == "__main__":
    main()
