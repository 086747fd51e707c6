"""Wall and CPU time of the 78-point flutter map of the baseline card (paper Sec. IV A; target <= 10 s on 2 cores).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/flutter_map.py [--workers N] [--no-switches]
Prints the wall time of the grid points (one coupled model, reduced wake and
dense tracked sweep per point), of the labelling and switch bisection, the
per-point mean, and the number of extra configurations the continuation and
the bisection needed. CPU time is that of this process plus its reaped worker
processes (``os.times``); the load average is printed (shared machine).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path


from zfold_mbs.card import load_card  # noqa: E402
from zfold_mbs.studies.flutter_map import MapGrid, analyse_point, flutter_map  # noqa: E402

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-switches", action="store_true", help="grid points and labels only")
    args = parser.parse_args()
    card = load_card(CARD)
    grid = MapGrid.paper()
    t = time.perf_counter()
    analyse_point(card, -0.25, 10.0)
    t_one = time.perf_counter() - t
    t, c = time.perf_counter(), os.times()
    fmap = flutter_map(card, grid, workers=args.workers, locate_switches=not args.no_switches)
    wall = time.perf_counter() - t
    c1 = os.times()
    cpu = (c1.user + c1.system + c1.children_user + c1.children_system
           - c.user - c.system - c.children_user - c.children_system)
    finite = sum(p.flutter_speed_vstar is not None for p in fmap.points)
    print(f"card {CARD.name}: grid {card.grid.beam_elements}/{card.grid.span_panels_per_component}/"
          f"{card.grid.chord_panels}, {card.grid.wake_rows} wake rows, r_s {card.reduction.structural_order}, "
          f"r_w {card.reduction.wake_order}, {card.flutter.speed_count} speeds")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"one configuration (in-process, warm): {t_one:.2f} s")
    print(f"78-point map, {args.workers} worker(s): wall {wall:.1f} s, cpu {cpu:.1f} s (target <= 10 s wall)  "
          f"{finite}/{len(fmap.points)} finite, {len(fmap.switches)} switches, "
          f"{fmap.extra_evaluations} extra configurations")


if __name__ == "__main__":
    main()
