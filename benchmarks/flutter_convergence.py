"""Goland flutter speed against the grid and the retained orders (docs/flutter.md table).

Each row changes one setting of models/goland.toml and prints the reduced-wake
flutter point (r_w = 8 unless the row changes it) and the full-order neutral
point recomputed from it (``zfold_mbs.flutter.study.full_order_neutral``), with
the deviation from SHARPy's 166 m/s / 69.3 rad/s (docs/references.md Sec. 4).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/flutter_convergence.py [row ...]
"""
import dataclasses
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent

ROWS = [
    ("card: 16 x 16 panels, 16 beam elements, wake 160 rows x c/16 (10 c), r_w 8, 2 vectors/family", {}, {}),
    ("wake order r_w = 4", {}, dict(wake_order=4)),
    ("wake order r_w = 12", {}, dict(wake_order=12)),
    ("wake order r_w = 16", {}, dict(wake_order=16)),
    ("wake length 5 c (80 rows x c/16)", dict(wake_rows=80), {}),
    ("wake length 20 c (320 rows x c/16)", dict(wake_rows=320), {}),
    ("wake spacing c/8 (80 rows, 10 c)", dict(wake_rows=80, wake_spacing=0.125), {}),
    ("wake spacing c/32 (320 rows, 10 c)", dict(wake_rows=320, wake_spacing=1 / 32), {}),
    ("chord panels 8", dict(chord_panels=8), {}),
    ("chord panels 24", dict(chord_panels=24), {}),
    ("span panels 8, beam elements 8", dict(span_panels=8, beam_elements=8), {}),
    ("span panels 24, beam elements 24", dict(span_panels=24, beam_elements=24), {}),
    ("span panels 32, beam elements 16", dict(span_panels=32), {}),
    ("chord panels 8, wake 80 rows x c/8 (wake row = panel length)", dict(chord_panels=8, wake_rows=80,
                                                                     wake_spacing=0.125), {}),
    ("chord panels 24, wake 240 rows x c/24 (wake row = panel length)", dict(chord_panels=24, wake_rows=240,
                                                                       wake_spacing=1 / 24), {}),
    ("structural vectors: 1 per family (IP, B, T)", {}, dict(vectors_per_family=1)),
    ("structural vectors: 3 per family", {}, dict(vectors_per_family=3)),
]


def main(selected):
    from zfold_mbs.card import load_card
    from zfold_mbs.flutter.study import flutter_study, full_order_neutral

    base = load_card(HERE.parent / "models" / "goland.toml")
    print("| # | change from models/goland.toml | U_f reduced [m/s] | U_f full [m/s] | vs 166 | "
          "omega_f full [rad/s] | vs 69.3 | time [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for i, (name, grid, red) in enumerate(ROWS):
        if selected and i not in selected:
            continue
        card = dataclasses.replace(base, grid=dataclasses.replace(base.grid, **grid),
                                   reduction=dataclasses.replace(base.reduction, **red))
        t0 = time.perf_counter()
        st = flutter_study(card)
        U, w = full_order_neutral(st)
        print(f"| {i} | {name} | {st.flutter_speed:.2f} | {U:.2f} | {100 * (U / 166 - 1):+.2f} % | {w:.2f} | "
              f"{100 * (w / 69.3 - 1):+.2f} % | {time.perf_counter() - t0:.1f} |", flush=True)


if __name__ == "__main__":
    main({int(a) for a in sys.argv[1:]})
