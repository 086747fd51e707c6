"""The scripts in examples/ run as they are, and their numbers are right.

Each example is loaded from its file and its ``main()`` called (what
``python examples/NAME.py`` does). References: the Euler-Bernoulli cantilever
P L^3 / (3 EI) for the tip mass on the Goland beam; SHARPy's linear UVLM
Goland flutter (166 m/s, 69.3 rad/s; docs/flutter.md) for the flutter study,
whose V-g figure must cross g = 0 at the study's flutter speed; the prescribed
fold schedule for the folding run's hinge histories.
"""
from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
API_EXAMPLES = ("build_wing.py", "flutter_study.py", "folding_simulation.py")  # run here


def _example(name: str):
    return runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name=f"example_{name}")


def test_every_example_is_run_by_a_test():
    # the three API examples run here; any other script in examples/ must be named by a test file
    tests = Path(__file__).resolve().parents[1]
    text = "\n".join(p.read_text() for p in tests.rglob("test_*.py"))
    untested = [p.name for p in EXAMPLES.glob("*.py") if p.name not in text]
    assert untested == []
    assert set(API_EXAMPLES) <= {p.name for p in EXAMPLES.glob("*.py")}


def test_build_wing_tip_mass_matches_euler_bernoulli():
    out = _example("build_wing")["main"]()
    # 16 geometrically exact elements, shear-rigid, deflection/length 6e-4 (linear regime):
    # measured -0.10 %; 0.5 % bounds the element discretization
    assert out["tip_deflection_m"] / out["euler_bernoulli_m"] == pytest.approx(1.0, abs=5e-3)


def test_flutter_study_figures_and_speed(tmp_path):
    from matplotlib.figure import Figure

    out = _example("flutter_study")["main"](str(tmp_path))
    st, figs = out["study"], out["figures"]
    # SHARPy 166 m/s, 69.3 rad/s (16 x 16 panels, 10-chord wake); ours +0.7 % / +0.3 % (README)
    assert st.flutter_speed == pytest.approx(166.0, rel=0.01)
    assert st.flutter_frequency == pytest.approx(69.3, rel=0.01)
    assert set(figs) == {"vg", "vf", "root_locus"}
    for name, fig in figs.items():
        assert isinstance(fig, Figure) and fig.canvas.manager is None  # outside pyplot: shown once inline
        assert (tmp_path / f"goland_{name}.png").stat().st_size > 10_000
    # the plotted controlling V-g line crosses zero at the flutter speed (to the sweep's resolution)
    ax = figs["vg"].axes[0]
    (line,) = [ln for ln in ax.lines if ln.get_label().startswith(st.controlling_label + " ")]
    x, g = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
    k = int(np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0))[0])
    u0 = x[k] - g[k] * (x[k + 1] - x[k]) / (g[k + 1] - g[k])
    assert abs(u0 - st.flutter_speed) < 0.5 * (x[k + 1] - x[k])


def test_folding_simulation_histories_follow_the_schedule():
    out = _example("folding_simulation")["main"]()
    h = out["histories"]
    t = h["t"]
    assert all(isinstance(v, np.ndarray) and v.shape == t.shape for v in h.values())
    # prescribed fold 0 -> 60 deg, smoothstep over 0.5 s: the hinge rotation is a constraint held to
    # the Newton tolerance (module docstring of zfold_mbs.simulation.run), far below 0.5 deg
    x = np.clip(t / 0.5, 0.0, 1.0)
    phi = 60.0 * x**3 * (10 - 15 * x + 6 * x**2)
    assert np.abs(h["theta12_deg"] - phi).max() < 0.5
    assert np.abs(h["theta23_deg"] + phi).max() < 0.5  # Z-fold: hinge 2 folds the other way
    assert t[-1] == pytest.approx(0.6, abs=1e-9) and math.isclose(h["theta12_deg"][-1], 60.0, abs_tol=0.5)
