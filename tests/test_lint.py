"""Static check: the pyflakes rules (ruff's F set) over every source tree.

An undefined name in a benchmark or an example only shows when that script runs;
this test finds it before a user does (it caught ``os`` missing from
``benchmarks/simulate.py``).  Fails with ruff's own one-line-per-finding report.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TREES = ["aero", "analyses", "zfold_mbs", "tests", "benchmarks", "examples"]


def _ruff() -> list[str]:
    exe = shutil.which("ruff")
    if exe is None:
        pytest.fail("ruff is a test dependency (pip install -e '.[test]')")
    return [exe]


def test_pyflakes_rules_clean():
    trees = [t for t in TREES if (ROOT / t).is_dir()]
    proc = subprocess.run(_ruff() + ["check", "--select", "F", "--output-format", "concise",
                                     "--no-cache", *trees],
                          cwd=ROOT, capture_output=True, text=True)
    n_findings = sum(1 for line in proc.stdout.splitlines() if line.count(":") >= 3)
    assert proc.returncode == 0 and n_findings == 0, proc.stdout + proc.stderr
