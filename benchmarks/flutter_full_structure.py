"""Wall and CPU time of flutter studies with the full structural basis at zero structural damping.

What ``zfold flutter CARD --structure full`` does after loading the card
(linearization with every structural degree of freedom, reduced wake, then
``zfold_mbs.flutter.study.flutter_study``), best of ``--repeat`` runs:

* the kinked three-segment test wing (tests/data/kinked_wing.toml: near-rigid
  joints, fold 30 deg, 6 chordwise panels, zeta_s = 0): 146 structural coordinates;
* Goland (models/goland.toml, zeta_s = 0 as the card): 96 structural coordinates.

At zeta_s = 0 both have dozens of high-frequency branches whose Re lam
changes sign far outside the wake resolution; the crossing rule
(``zfold_mbs.flutter.rule``) discards them from the bracket ends, before any
Newton refinement. Also printed: the flutter speed and how many branches are
'unresolved' and 'inert'. Target: the kinked wing in 10 s or less.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/flutter_full_structure.py [--repeat 1]
"""
import argparse
import dataclasses
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = (("kinked wing, full basis, zeta_s = 0", ROOT / "tests" / "data" / "kinked_wing.toml"),
         ("Goland, full basis, zeta_s = 0", ROOT / "models" / "goland.toml"))


def _full(card):
    red = dataclasses.replace(card.reduction, structural_basis="full", structural_order=None)
    return dataclasses.replace(card, reduction=red)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args(argv)
    from zfold_mbs.card import load_card
    from zfold_mbs.flutter.study import flutter_study
    from zfold_mbs.structure.basis import component_modes

    for name, path in CASES:
        card = _full(load_card(path))
        best = None
        for _ in range(max(1, args.repeat)):
            component_modes.cache_clear()   # every run from the card, as one ``zfold flutter`` process
            t0, c0 = time.perf_counter(), time.process_time()
            st = flutter_study(card)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            if best is None or wall < best[0]:
                best = (wall, cpu, st)
        wall, cpu, st = best
        count = {s: sum(b.status == s for b in st.branches) for s in ("crossing", "unresolved", "inert")}
        print(f"{name:<40} wall {wall:6.2f} s  cpu {cpu:6.2f} s  n_q {st.primitives.n_q:4d}  "
              f"U_f {st.flutter_speed:.6f} m/s ({st.controlling_label})  branches {len(st.branches)}: "
              f"{count['crossing']} crossing, {count['unresolved']} unresolved, {count['inert']} inert")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
