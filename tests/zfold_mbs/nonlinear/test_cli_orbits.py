"""`zfold orbits`: exit codes, one-line errors, the JSON document against the library."""
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.app.cli import main

BASELINE = Path(__file__).resolve().parents[3] / "models" / "zfold_baseline.toml"


@pytest.mark.parametrize("argv,word", [(["--beta", "-1"], "--beta"), (["--periods", "0"], "--periods")])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, word):
    assert main(["orbits", str(BASELINE), "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


@pytest.mark.slow
def test_document_keys_and_values(tmp_path, capsys):
    # the whole command (about 90 s): the keys of the issue; the period ratio and the multipliers'
    # moduli recomputed from the written numbers
    assert main(["orbits", str(BASELINE), "--out", str(tmp_path), "--periods", "5"]) == 0
    doc = json.loads((tmp_path / "orbits.json").read_text())
    for key in ("point", "omega0_rad_s", "lambda_hat", "coefficients", "orbits", "period_ratio",
                "hinge_sweep", "time_domain_check"):
        assert key in doc
    high, mixed = doc["orbits"]
    assert (high["kind"], mixed["kind"]) == ("high_dominant", "mixed")
    assert doc["period_ratio"] == pytest.approx(mixed["period_s"] / high["period_s"], rel=1e-12)
    for o in doc["orbits"]:
        assert o["period_s"] * doc["omega0_rad_s"] == pytest.approx(o["period_tau"], rel=1e-12)
        rho = np.array([complex(*m) for m in o["floquet_multipliers"]])
        k = np.argmin(np.abs(rho - 1))
        assert o["largest_nontrivial_modulus"] == pytest.approx(np.abs(np.delete(rho, k)).max(), rel=1e-12)
        assert o["closure_26_state"] < 1e-4
    assert [r["beta"] for r in doc["hinge_sweep"]] == [0.0, 0.25, 0.762, 1.5]
    for name in ("fig20.png", "fig21.png", "fig22.png"):
        assert (tmp_path / name).stat().st_size > 0
