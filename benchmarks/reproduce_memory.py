"""Peak resident memory of `zfold reproduce` from scratch: per stage, per process and in all.

Usage: OMP_NUM_THREADS=1 python benchmarks/reproduce_memory.py [--workers N] [--out DIR]
       [--tree DIR] [--compare-commit DIR] [--repeat K] [--interval S]

Runs ``python -m zfold_mbs.app.cli reproduce --out DIR`` (a fresh DIR, so the
stage cache ``DIR/.cache`` is empty, and the default 2 side-by-side stages unless
``--workers``) with ``PYTHONPATH`` set to the tree under test, and samples the
process tree every ``--interval`` seconds (``/proc/<pid>/status``: VmRSS and
VmHWM, via psutil for the tree). Prints, in MiB:

* per stage: the peak resident size of the process that ran it over the
  stage's run (the stage resets its process's high-water mark at its start,
  ``/proc/self/clear_refs`` 5, and reads VmHWM at its end), the resident size
  left when it ended, and the process id;
* per process (client: the command; worker-N: the processes that ran stages,
  a fresh one per stage, or dask worker processes for a tree that runs its
  stages on a local dask cluster; others by name): the
  peak (the largest sampled VmHWM / VmRSS);
* the sum of the per-process peaks and the peak of the simultaneous sum of all
  resident sizes (the machine's need);
* the load average (shared machine: memory figures are stable, wall times are not).

With ``--compare-commit DIR`` the same run is made for the tree ``DIR``,
alternating with this one ``--repeat`` times. The stages are wrapped to record
their process and times (a wrapper defined here, pickled by value to the workers);
the stage functions themselves are the tree's own.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import psutil

HERE = Path(__file__).resolve()
TREE = HERE.parents[1]
MIB = 2.0**20


# ---------------------------------------------------------------------- child side (runs the command)
def _status_kib(field_name: str) -> int:
    """One ``kB`` field of /proc/self/status (e.g. VmHWM) [KiB]; 0 when absent."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field_name + ":"):
                return int(line.split()[1])
    return 0


def _recorded(name: str, run, log: str, card_path, out_dir, previous):
    """Run one stage, appending ``{stage, pid, t0, t1, hwm_kib, rss_kib}`` to `log` (one JSON line)."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:  # reset this process's VmHWM to its VmRSS
            fh.write("5")
        reset = True
    except OSError:
        reset = False
    t0 = time.time()
    out = run(card_path, out_dir, previous)
    rec = {"stage": name, "pid": os.getpid(), "t0": t0, "t1": time.time(), "hwm_kib": _status_kib("VmHWM"),
           "rss_kib": _status_kib("VmRSS"), "reset": reset}
    with open(log, "a") as fh:
        fh.write(json.dumps(rec) + "\n")
    return out


class _Recorded:
    """A stage's run function wrapped by :func:`_recorded` (picklable; same source, so the same cache key)."""

    def __init__(self, name: str, run, log: str):
        self.name, self.__wrapped__, self.log = name, run, log
        self.__qualname__ = run.__qualname__

    def __call__(self, card_path, out_dir, previous):
        return _recorded(self.name, self.__wrapped__, self.log, card_path, out_dir, previous)


def _child(out: str, log: str, workers: int | None) -> int:
    """`zfold reproduce --out OUT` in this process, every stage wrapped by :func:`_recorded`."""
    import dataclasses

    import zfold_mbs.app.reproduce as rp
    from zfold_mbs.app.cli import main

    own = rp.stages

    def stages():
        return [dataclasses.replace(st, run=_Recorded(st.name, st.run, log)) for st in own()]

    rp.stages = stages
    argv = ["reproduce", "--out", out] + ([] if workers is None else ["--workers", str(workers)])
    return main(argv)


# ---------------------------------------------------------------------- parent side (samples the tree)
@dataclass
class Sampled:
    """Sampled memory of one process [bytes]."""

    name: str
    peak: int = 0
    first_seen: float = 0.0


@dataclass
class RunMemory:
    """Memory figures of one reproduce run."""

    tree: str
    wall_s: float = 0.0
    procs: dict[int, Sampled] = field(default_factory=dict)
    peak_sum: int = 0
    stages: list[dict] = field(default_factory=list)
    returncode: int = 0


def _hwm_rss(proc: psutil.Process) -> int:
    """max(VmHWM, VmRSS) of `proc` [bytes] (VmHWM since its last reset)."""
    hwm = rss = 0
    with open(f"/proc/{proc.pid}/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                hwm = int(line.split()[1]) * 1024
            elif line.startswith("VmRSS:"):
                rss = int(line.split()[1]) * 1024
    return max(hwm, rss)


def _rss(proc: psutil.Process) -> int:
    """VmRSS of `proc` [bytes]."""
    return proc.memory_info().rss


def _role(proc: psutil.Process, root: int) -> str:
    """Short name of a process of the tree: client, a dask worker, or its executable name."""
    if proc.pid == root:
        return "client"
    try:
        cmd = " ".join(proc.cmdline())
    except psutil.Error:
        return "?"
    if "multiprocessing.spawn" in cmd or "spawn_main" in cmd:
        return "worker"
    if "resource_tracker" in cmd:
        return "resource_tracker"
    return proc.name()


def measure(tree: Path, workers: int | None, interval: float, out: Path | None) -> RunMemory:
    """One from-scratch reproduce run of `tree`, sampled every `interval` [s]."""
    tmp = tempfile.mkdtemp(prefix="zfold-mem-")
    out = Path(out) if out is not None else Path(tmp) / "out"
    if out.exists() and any(out.iterdir()):
        raise SystemExit(f"--out {out}: not empty (the run must start from scratch)")
    log = Path(tmp) / "stages.jsonl"
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1")}
    cmd = [sys.executable, str(HERE), "--child", "--out", str(out), "--log", str(log)]
    if workers is not None:
        cmd += ["--workers", str(workers)]
    res = RunMemory(tree=str(tree))
    t0 = time.time()
    with open(Path(tmp) / "stdout.txt", "w") as so, open(Path(tmp) / "stderr.txt", "w") as se:
        child = subprocess.Popen(cmd, env=env, stdout=so, stderr=se, cwd=tmp)
        root = psutil.Process(child.pid)
        while child.poll() is None:
            total = 0
            try:
                tree_procs = [root] + root.children(recursive=True)
            except psutil.Error:
                tree_procs = []
            for p in tree_procs:
                try:
                    peak, rss = _hwm_rss(p), _rss(p)
                except (psutil.Error, OSError):
                    continue
                s = res.procs.get(p.pid)
                if s is None:
                    s = res.procs[p.pid] = Sampled(_role(p, child.pid), 0, time.time() - t0)
                s.peak = max(s.peak, peak)
                total += rss
            res.peak_sum = max(res.peak_sum, total)
            time.sleep(interval)
    res.wall_s = time.time() - t0
    res.returncode = child.returncode
    if child.returncode != 0:
        print((Path(tmp) / "stderr.txt").read_text()[-3000:], file=sys.stderr)
    if log.is_file():
        res.stages = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    res.out = out  # type: ignore[attr-defined]
    return res


def report(res: RunMemory) -> None:
    """Print the figures of one run [MiB]."""
    names: dict[int, str] = {}
    k = 0
    for pid, s in sorted(res.procs.items(), key=lambda kv: kv[1].first_seen):
        if s.name == "worker":
            names[pid] = f"worker-{k}"
            k += 1
        else:
            names[pid] = s.name
    print(f"tree {res.tree}: {res.wall_s:.0f} s wall, exit {res.returncode}, results {res.out}/results.json")
    print(f"  {'stage':<14} {'process':<10} {'pid':>7} {'peak':>8} {'left':>8} {'wall [s]':>9}")
    for r in sorted(res.stages, key=lambda r: r["t0"]):
        print(f"  {r['stage']:<14} {names.get(r['pid'], '?'):<10} {r['pid']:>7} {r['hwm_kib'] / 1024:>8.0f} "
              f"{r['rss_kib'] / 1024:>8.0f} {r['t1'] - r['t0']:>9.1f}" + ("" if r.get("reset") else "  (no reset)"))
    print(f"  {'process':<18} {'pid':>7} {'peak':>8}")
    big = 0
    for pid, s in sorted(res.procs.items(), key=lambda kv: kv[1].first_seen):
        if s.peak >= 20 * MIB:
            print(f"  {names[pid]:<18} {pid:>7} {s.peak / MIB:>8.0f}")
        big += s.peak
    print(f"  sum of per-process peaks {big / MIB:.0f} MiB; peak of the simultaneous sum {res.peak_sum / MIB:.0f} MiB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--log", help=argparse.SUPPRESS)
    parser.add_argument("--out", default=None, help="output folder of the run (default: a fresh temporary one)")
    parser.add_argument("--workers", type=int, default=None, help="--workers of reproduce (default: its default)")
    parser.add_argument("--tree", default=str(TREE), metavar="DIR", help="the tree under test (default: this one)")
    parser.add_argument("--compare-commit", default=None, metavar="DIR", help="another tree, run alternating")
    parser.add_argument("--repeat", type=int, default=1, help="runs per tree")
    parser.add_argument("--interval", type=float, default=0.2, help="sampling interval [s]")
    args = parser.parse_args()
    if args.child:
        raise SystemExit(_child(args.out, args.log, args.workers))
    trees = [Path(args.tree).resolve()] + ([Path(args.compare_commit).resolve()] if args.compare_commit else [])
    if args.out is not None and (len(trees) > 1 or args.repeat > 1):
        raise SystemExit("--out: only for a single run")
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (before)")
    for _ in range(args.repeat):
        for tree in trees:
            report(measure(tree, args.workers, args.interval, args.out))
            print(f"load average {os.getloadavg()[0]:.2f} (after)")


if __name__ == "__main__":
    main()
