"""Fine aerodynamic grids: wall time, CPU time and peak memory of whole flutter cases.

Two grids, each case in its own process (it reports its own CPU time and peak
resident set, ``resource.getrusage(RUSAGE_SELF)``), printed as
wall / CPU seconds and peak RSS [MB]:

* the kinked three-segment wing (``tests/data/kinked_wing_stiff.toml``: rigid joints, fold
  30 deg, 3 x 8 spanwise panels) at 24 chordwise panels with the wake at panel
  spacing (dx_w = c/24, 173 rows = 7.2 c): ``zfold flutter --full-order`` and the
  reduced path (r_w = 4); for comparison the same wing at 12 chordwise panels
  (87 rows of c/12) in full order;
* the paper's finest spatial reference, Eq. (24), on the baseline card at
  (eps_A, phi) = (-0.20, 0 deg): N_e = N_v = 16, N_u = 6, L_w/c = 9.6,
  dx_w/c = 0.15 (64 rows), reduced (r_w = 4) and full-order.

Each case is ``zfold flutter CARD [--full-order] --json`` on a card written to a
temporary folder (the same code path as the command).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/fine_grid.py [--cases kinked24-full ...]

Targets: kinked wing full order at 24 chordwise panels <= 30 s and <= 2 GB; Eq. (24)
within 2 GB. The full-order cases use the structured wake (``analyses.structured``): its
moments X N^j Y of the row transport grow like (1/dx)^j and, at 173 rows of c/24,
would pass the double range (~1e367) unscaled; they are stored for N / s (s a power of
two), without which the Newton seeds fail and tracking falls back to a dense
eigen-solve of the whole 4210-state pencil (> 11 min, 2.4 GB).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the child runs the command and reports its own CPU time and peak resident set on its last stderr line
_CHILD = ("import json, resource, sys\n"
          "from zfold_mbs.app.cli import main\n"
          "rc = main(sys.argv[1:])\n"
          "u = resource.getrusage(resource.RUSAGE_SELF)\n"
          "sys.stderr.write(json.dumps({'cpu': u.ru_utime + u.ru_stime, 'maxrss_kb': u.ru_maxrss}) + '\\n')\n"
          "sys.exit(rc)\n")


def _grid(text: str, **keys) -> str:
    for key, value in keys.items():
        text, n = re.subn(rf"^{key} = .*$", f"{key} = {value}", text, count=1, flags=re.M)
        if n != 1:
            raise SystemExit(f"fine_grid: card has no key {key}")
    return text


def _cards(tmp: Path) -> dict[str, tuple[Path, bool]]:
    kinked = (ROOT / "tests" / "data" / "kinked_wing_stiff.toml").read_text()
    k24 = tmp / "kinked24.toml"
    k24.write_text(_grid(kinked, chord_panels=24, wake_rows=173, wake_spacing=1.0 / 24.0))
    k12 = tmp / "kinked12.toml"
    k12.write_text(_grid(kinked, chord_panels=12, wake_rows=87, wake_spacing=1.0 / 12.0))
    base = (ROOT / "models" / "zfold_baseline.toml").read_text()
    eq24 = tmp / "eq24.toml"
    eq24.write_text(_grid(base, beam_elements=16, span_panels=16, chord_panels=6, wake_rows=64, wake_spacing=0.15))
    return {"kinked24-full": (k24, True), "kinked24-reduced": (k24, False), "kinked12-full": (k12, True),
            "eq24-reduced": (eq24, False), "eq24-full": (eq24, True)}


def _run(card: Path, full_order: bool) -> tuple[dict, float, float, float]:
    cmd = [sys.executable, "-c", _CHILD, "flutter", str(card), "--json"]
    if full_order:
        cmd.append("--full-order")
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1",
                                                                       "OPENBLAS_NUM_THREADS": "1"})
    wall = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"fine_grid: {card.name} failed: {out.stderr.strip()[-400:]}")
    usage = json.loads(out.stderr.strip().splitlines()[-1])
    return json.loads(out.stdout), wall, usage["cpu"], usage["maxrss_kb"] / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=None, help="subset of the cases (default all)")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        cards = _cards(Path(tmp))
        for name in args.cases or list(cards):
            card, full = cards[name]
            doc, wall, cpu, rss = _run(card, full)
            print(f"{name:<18} wall {wall:7.2f} s  cpu {cpu:7.2f} s  peak RSS {rss:7.0f} MB  "
                  f"U_f {doc['flutter_speed_m_s']:.4f} m/s  omega_f {doc['flutter_frequency_rad_s']:.4f} rad/s "
                  f"({doc['controlling_branch']})")


if __name__ == "__main__":
    main()
