"""Wall and CPU time of the 78-point flutter map of the baseline card (paper Sec. IV A; target <= 10 s on 2 cores).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/flutter_map.py [--workers N] [--no-switches]
       OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/flutter_map.py --against TREE [--pairs N] [--workers N]

With ``--against TREE`` (another checkout of the repository, e.g. a worktree of
an older commit) the command ``zfold flutter-map models/zfold_baseline.toml
--out DIR --quiet --workers N`` is run N pairs of times alternately with this
tree's code and TREE's (each run a fresh process, PYTHONPATH set to its tree;
the order within a pair alternates), and it prints per run the wall time of the
whole command, its CPU (the process and its reaped workers) and the CPU of the
engine tasks, the load average; then the medians and the ratios TREE / this
tree, and how far the two maps' numbers differ (V* and f* relative, controlling
branches, switches).

Otherwise it prints, in this order:
* one configuration in this process (warm) and one fold-angle task (all 6
  offsets of one fold, the UVLM blocks built once), CPU per configuration;
* the start of the local dask cluster (its workers - 1 processes up; this
  process is the other lane, ``Engine(main_lane=True)``);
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
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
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


def _child(out: str, workers: int) -> None:
    """One ``zfold flutter-map`` command in this process, its engine tasks timed; prints a JSON line."""
    from zfold_mbs.app.cli import main as cli_main
    from zfold_mbs.studies import engine as engine_mod

    task_cpu = [0.0]
    pipeline = engine_mod.Engine.pipeline

    def timed(self, fn, tasks, then):
        def then_timed(i, timed_result):
            cpu_task, _, result = timed_result
            task_cpu[0] += cpu_task
            return then(i, result)
        return pipeline(self, _timed_task, tasks, then_timed)

    engine_mod.Engine.pipeline = timed
    t0 = time.perf_counter()
    rc = cli_main(["flutter-map", str(CARD), "--out", out, "--quiet", "--workers", str(workers)])
    print(json.dumps({"rc": rc, "command_wall": time.perf_counter() - t0, "task_cpu": task_cpu[0]}))


def _run(tree: Path, out: str, workers: int) -> dict:
    """A fresh process running :func:`_child` on `tree`'s code: wall, CPU (with reaped children), task CPU."""
    env = dict(os.environ, PYTHONPATH=str(tree), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    load = os.getloadavg()[0]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", out, "--workers", str(workers)],
                          env=env, cwd=str(tree), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{tree}: the map failed:\n{proc.stderr[-3000:]}")
    rec = json.loads(proc.stdout.strip().splitlines()[-1])
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return {"wall": wall, "cpu": cpu, "task_cpu": rec["task_cpu"], "load": load}


def _compare(a: Path, b: Path) -> str:
    """How far the numbers of two flutter_map.json differ (V*, f* relative; branches; switches)."""
    da, db = (json.loads(p.read_text()) for p in (a, b))
    worst, ctrl = 0.0, 0
    for p, q in zip(da["points"], db["points"]):
        ctrl += p["controlling_branch"] != q["controlling_branch"]
        pairs = [(p["flutter_speed_vstar"], q["flutter_speed_vstar"])]
        pairs += [(p[n][k], q[n][k]) for n in ("L", "H") for k in ("neutral_speed_vstar", "frequency_ratio")]
        for x, y in pairs:
            if x is None or y is None:
                ctrl += (x is None) != (y is None)
            else:
                worst = max(worst, abs(x - y) / abs(x))
    sa, sb = da["switches"], db["switches"]
    same = len(sa) == len(sb) and all((s["offset"], s["from"], s["to"]) == (t["offset"], t["from"], t["to"])
                                      for s, t in zip(sa, sb))
    moved = max((abs(s["fold_deg"] - t["fold_deg"]) for s, t in zip(sa, sb)), default=0.0) if same else float("nan")
    return (f"{len(da['points'])} points: V*, f* differ by at most {worst:.2e} relative, {ctrl} differing "
            f"controlling branches or crossings; {len(sa)} vs {len(sb)} switches, same offsets and branches: {same}, "
            f"fold angles moved by at most {moved:.4f} deg")


def against(other: Path, pairs: int, workers: int) -> None:
    here = Path(__file__).resolve().parents[1]
    other = other.resolve()
    runs: dict[str, list[dict]] = {"this": [], "other": []}
    print(f"zfold flutter-map {CARD.name} --workers {workers}: this tree {here} against {other}, "
          f"{pairs} alternating pairs, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        outs = {"this": os.path.join(tmp, "this"), "other": os.path.join(tmp, "other")}
        for k in range(pairs):
            order = ("other", "this") if k % 2 == 0 else ("this", "other")
            for which in order:
                r = _run(here if which == "this" else other, outs[which], workers)
                runs[which].append(r)
                print(f"  pair {k + 1} {which:5s}: wall {r['wall']:6.2f} s, CPU {r['cpu']:6.2f} s, "
                      f"task CPU {r['task_cpu']:6.2f} s, load {r['load']:.1f}", flush=True)
        med = {w: {q: statistics.median(r[q] for r in runs[w]) for q in ("wall", "cpu", "task_cpu")} for w in runs}
        for w in ("other", "this"):
            print(f"median {w:5s}: wall {med[w]['wall']:.2f} s, CPU {med[w]['cpu']:.2f} s, "
                  f"task CPU {med[w]['task_cpu']:.2f} s")
        pair_wall = [o["wall"] / t["wall"] for o, t in zip(runs["other"], runs["this"])]
        print(f"ratio other / this (medians): wall {med['other']['wall'] / med['this']['wall']:.2f}, "
              f"CPU {med['other']['cpu'] / med['this']['cpu']:.2f}, "
              f"task CPU {med['other']['task_cpu'] / med['this']['task_cpu']:.2f}; "
              f"per pair wall {', '.join(f'{x:.2f}' for x in pair_wall)}")
        print(_compare(Path(outs["other"]) / "flutter_map.json", Path(outs["this"]) / "flutter_map.json"))
    print(f"load average {os.getloadavg()[0]:.1f} (after)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-switches", action="store_true", help="grid points and labels only")
    parser.add_argument("--against", type=Path, metavar="TREE",
                        help="another checkout: run the CLI map alternately with its code and this tree's")
    parser.add_argument("--pairs", type=int, default=3, help="alternating pairs with --against (default 3)")
    parser.add_argument("--child", metavar="OUT", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        _child(args.child, args.workers)
        return
    if args.against is not None:
        against(args.against, args.pairs, args.workers)
        return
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
    with Engine(workers=args.workers, main_lane=True) as engine:
        if engine.distributed:
            engine.client.wait_for_workers(args.workers - 1 if engine.main_lane else args.workers, timeout=120)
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
    print(f"cluster start ({args.workers - 1 if args.workers > 1 else 0} worker process(es); this process "
          f"is the other lane): {t_start:.2f} s")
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
