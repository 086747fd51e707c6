"""`zfold normal-form`: exit codes, one-line errors, the JSON document against the library."""
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.app.cli import main

MODELS = Path(__file__).resolve().parents[3] / "models"
BASELINE = MODELS / "zfold_baseline.toml"


@pytest.mark.parametrize("argv,word", [
    (["--beta", "-1"], "--beta"),
    (["--beta", "nan"], "--beta"),
    (["--point", "-0.29", "15", "-1"], "vstar"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, word):
    assert main(["normal-form", str(BASELINE), "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


@pytest.mark.slow
def test_document_keys_and_values(tmp_path, capsys):
    # the whole command (about 30 s): the keys of the issue, the restoring-force order and the
    # gauge-invariant combinations recomputed from the written coefficients
    assert main(["normal-form", str(BASELINE), "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "normal_form.json").read_text())
    for key in ("point", "beta", "rho_work", "omega0_rad_s", "eigenvalues_hat", "coefficients", "invariants",
                "restoring_force_check", "reconstruction"):
        assert key in doc
    assert doc["omega0_rad_s"] == pytest.approx(2 * np.pi * 4.5, rel=1e-12)
    assert abs(doc["restoring_force_check"]["observed_order"] - 4.0) < 0.3
    c = {k: complex(*v) for k, v in doc["coefficients"].items()}
    i1 = (2 * c["a_LL"] + c["a_HL"]) / (c["c"] * c["d"])
    assert complex(*doc["invariants"]["I1"]) == pytest.approx(i1, rel=1e-12)
    assert {r["point"] for r in doc["reconstruction"]} == {"P0", "Ps"}
    # P0 with its own form; P_s with P0's form unfolded (the paper's Table 6) and with its own
    assert sorted({(r["point"], r["normal_form"]) for r in doc["reconstruction"]}) == [
        ("P0", "own"), ("Ps", "P0 unfolded"), ("Ps", "own")]
    assert len(doc["reconstruction"]) == 9
    for name in ("fig14.png", "fig16.png", "fig17.png", "fig18.png", "fig19.png"):
        assert (tmp_path / name).stat().st_size > 0
