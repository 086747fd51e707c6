"""Study pipeline: cache hits reproduce results exactly; an interrupted stage keeps earlier files."""
import json

import pytest

from zfold_mbs.app.pipeline import Stage, StageOutput, run_study

CALLS = {"n": 0}


def _square(card, out, prev):
    CALLS["n"] += 1
    x = float(card.read_text().split("=")[1])
    return StageOutput({"x2": x * x}, f"x^2 = {x * x}")


def _boom(card, out, prev):
    raise KeyboardInterrupt


def test_cache_reuses_identical_results_and_recomputes_on_card_change(tmp_path):
    card = tmp_path / "c.toml"
    card.write_text("x = 3.0")
    out = tmp_path / "out"
    CALLS["n"] = 0
    r1 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    r2 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    assert CALLS["n"] == 1 and r2.cached["sq"]
    assert r1.results["sq"]["x2"] == r2.results["sq"]["x2"] == 9.0
    card.write_text("x = 4.0")
    r3 = run_study(card, out, [Stage("sq", "Square", _square)], "t", progress=False)
    assert CALLS["n"] == 2 and r3.results["sq"]["x2"] == 16.0
    assert json.loads((out / "results.json").read_text())["stages"]["sq"]["x2"] == 16.0


def test_interrupted_stage_leaves_complete_earlier_outputs(tmp_path):
    card = tmp_path / "c.toml"
    card.write_text("x = 2.0")
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        run_study(card, out, [Stage("sq", "Square", _square), Stage("b", "Boom", _boom)], "t",
                  progress=False)
    data = json.loads((out / "results.json").read_text())
    assert data["stages"] == {"sq": {"x2": 4.0}}
    assert "x^2 = 4.0" in (out / "report.md").read_text()
    assert not [p for p in out.rglob("*") if ".tmp" in p.name]
