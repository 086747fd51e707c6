"""Wall and CPU time of the 78-point flutter map of the baseline card (paper Sec. IV A; target <= 10 s on 2 cores).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/flutter_map.py [--workers N] [--no-switches]

Prints, in this order:
* one configuration in this process (warm) and one fold-angle task (all 6
  offsets of one fold, the UVLM blocks built once), CPU per configuration;
* the start of the local dask cluster (workers up);
* the map on that cluster: wall, CPU (this process plus its reaped worker
  processes, ``os.times``; the workers are reaped when the cluster closes),
  when the last grid point and the last switch arrived (the switch tasks start
  as soon as their fold interval is labelled, so the two phases overlap),
  configurations analysed (78 grid points + switch probes + continuation
  midpoints); the CPU time of the engine tasks, in all and per worker;
* the load average (shared machine: wall times need an idle machine).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from zfold_mbs.card import load_card
from zfold_mbs.studies.engine import Engine
from zfold_mbs.studies.flutter_map import MapGrid, analyse_fold, analyse_point, flutter_map

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def _timed_task(args):
    """The map's engine task, with its CPU time and worker process id (pickled by value)."""
    import os as _os
    import time as _time

    from zfold_mbs.studies.flutter_map import _pool_task

    c = _time.process_time()
    result = _pool_task(args)
    return _time.process_time() - c, _os.getpid(), result


def _cpu() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-switches", action="store_true", help="grid points and labels only")
    args = parser.parse_args()
    card = load_card(CARD)
    grid = MapGrid.paper()
    print(f"card {CARD.name}: grid {card.grid.beam_elements}/{card.grid.span_panels_per_component}/"
          f"{card.grid.chord_panels}, {card.grid.wake_rows} wake rows, r_s {card.reduction.structural_order}, "
          f"r_w {card.reduction.wake_order}, {card.flutter.speed_count} speeds")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (before)")
    analyse_point(card, -0.25, 10.0)
    t = time.process_time()
    analyse_point(card, -0.25, 12.0)
    t_one = time.process_time() - t
    t = time.process_time()
    analyse_fold(card, grid.offsets, 20.0)
    t_fold = time.process_time() - t
    print(f"one configuration (in-process, warm): CPU {t_one:.3f} s; one fold task ({len(grid.offsets)} offsets): "
          f"CPU {t_fold:.2f} s = {t_fold / len(grid.offsets):.3f} s per configuration")

    arrivals = {"grid": 0.0, "switch": 0.0}
    task_cpu: dict[int, float] = {}
    t0 = time.perf_counter()
    c0 = _cpu()
    with Engine(workers=args.workers) as engine:
        if engine.distributed:
            engine.client.wait_for_workers(args.workers, timeout=120)
        t_start = time.perf_counter() - t0
        pipeline = engine.pipeline

        def timed(fn, tasks, then):  # record task CPU and when the last grid point / switch arrived
            def then_timed(i, timed_result):
                cpu_task, pid, result = timed_result
                task_cpu[pid] = task_cpu.get(pid, 0.0) + cpu_task
                arrivals["grid" if result[0] == "fold" else "switch"] = time.perf_counter() - t1
                return then(i, result)
            return pipeline(_timed_task, tasks, then_timed)

        engine.pipeline = timed
        t1 = time.perf_counter()
        fmap = flutter_map(card, grid, engine=engine, locate_switches=not args.no_switches)
        wall = time.perf_counter() - t1
    cpu = _cpu() - c0
    finite = sum(p.flutter_speed_vstar is not None for p in fmap.points)
    n_conf = grid.n_points + fmap.extra_evaluations
    print(f"cluster start ({args.workers} worker(s)): {t_start:.2f} s")
    print(f"78-point map, {args.workers} worker(s): wall {wall:.1f} s (+ {t_start:.1f} s cluster start = "
          f"{wall + t_start:.1f} s; target <= 10 s), cpu {cpu:.1f} s including the cluster; "
          f"last grid point at {arrivals['grid']:.1f} s, last switch at {arrivals['switch']:.1f} s")
    print(f"{finite}/{len(fmap.points)} finite, {len(fmap.switches)} switches, {n_conf} configurations "
          f"({fmap.extra_evaluations} beyond the grid), CPU {cpu / n_conf:.3f} s per configuration overall")
    busy = ", ".join(f"{v:.1f}" for v in sorted(task_cpu.values()))
    print(f"task CPU {sum(task_cpu.values()):.1f} s in all (per worker process: {busy} s); with idle cores the "
          f"wall time is bounded below by the cluster start plus the busiest worker")
    print(f"load average {os.getloadavg()[0]:.1f} (after)")


if __name__ == "__main__":
    main()
