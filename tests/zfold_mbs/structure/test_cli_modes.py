"""`zfold check` and `zfold modes`: exit codes, one-line errors, JSON against the library."""
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.structure.basis import structural_model
from zfold_mbs.card import load_card
from zfold_mbs.app.cli import main

MODELS = Path(__file__).resolve().parents[3] / "models"
BASELINE = MODELS / "zfold_baseline.toml"


@pytest.mark.parametrize("card", ["zfold_baseline.toml", "goland.toml"])
def test_check_accepts_shipped_cards(card, capsys):
    assert main(["check", str(MODELS / card)]) == 0
    assert ": ok" in capsys.readouterr().out


@pytest.mark.parametrize(
    "text,key",
    [
        (BASELINE.read_text().replace("chord = 0.18", "chord = -0.18", 1), "component[1].chord"),
        (BASELINE.read_text().replace("fold_deg = 0.0", "fold_deg = 90.0"), "configuration.fold_deg"),
        (BASELINE.read_text() + "\n[extra]\nx = 1\n", "extra"),
        ("[model\n", "not valid TOML"),
    ],
)
def test_check_rejects_bad_card_with_one_line(tmp_path, capsys, text, key):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    assert main(["check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and key in err


def test_check_missing_file_exits_2(tmp_path, capsys):
    assert main(["check", str(tmp_path / "none.toml")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_modes_json_equals_library(capsys):
    assert main(["modes", str(BASELINE), "--fold", "30", "--offset", "-0.3", "--count", "6", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"full_order_hz", "reduced_hz", "reduced_labels"}
    sm = structural_model(load_card(BASELINE).with_configuration(offset=-0.3, fold_deg=30.0))
    # same computation through the CLI: identical to round-off of the JSON float repr
    np.testing.assert_allclose(out["full_order_hz"], sm.full.frequencies_hz[:6], rtol=1e-12)
    np.testing.assert_allclose(out["reduced_hz"], sm.frequencies_hz[:6], rtol=1e-12)
    assert out["reduced_labels"] == list(sm.mode_labels[:6])
    assert out["full_order_hz"] == sorted(out["full_order_hz"])
    assert out["reduced_labels"][0] == "B1"  # first mode: out-of-plane bending of the root component


def test_modes_table_and_bad_options(capsys):
    assert main(["modes", str(BASELINE), "--count", "3"]) == 0
    table = capsys.readouterr().out.splitlines()
    assert len(table) == 2 + 3
    for argv, key in (
        (["modes", str(BASELINE), "--fold", "95"], "configuration.fold_deg"),
        (["modes", str(BASELINE), "--count", "0"], "--count"),
        (["modes", str(BASELINE), "--offset", "nan"], "--offset"),
    ):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and key in err
