"""Cards shipped with the package (zfold_mbs.cards), `zfold cards`, `zfold --version`, non-editable install.

References: the shipped files are byte-identical to the repository's models/
folder; a card loaded by name equals the card loaded by path; the version
printed is the package metadata's; a wheel built from the tree (a plain,
non-editable install) contains every card, and from an unrelated directory
`zfold cards` lists them and `zfold check goland` reads the installed copy.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from zfold_mbs import __version__
from zfold_mbs.app.cli import main
from zfold_mbs.card import load_card
from zfold_mbs.cards import find_card, shipped_cards

REPO = Path(__file__).resolve().parents[3]
MODELS = REPO / "models"


def test_shipped_cards_are_the_repo_models():
    cards = shipped_cards()
    assert set(cards) == {p.stem for p in MODELS.glob("*.toml")} >= {"goland", "zfold_baseline"}
    for name, path in cards.items():
        assert path.read_bytes() == (MODELS / f"{name}.toml").read_bytes()


def test_load_by_name_equals_load_by_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no models/ here: found through the package
    for name in ("goland", "zfold_baseline.toml"):
        a, b = load_card(name), load_card(MODELS / Path(name).with_suffix(".toml").name)
        assert a.model == b.model and a.components == b.components and a.grid == b.grid
    with pytest.raises(FileNotFoundError, match="shipped"):
        find_card("no_such_card")


def test_cli_cards_version_and_missing_card(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["cards", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert {r["name"] for r in rows} == set(shipped_cards())
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"zfold-mbs {__version__}"
    assert main(["check", "no_such_card"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "no_such_card" in err and "goland" in err


def test_version_matches_the_distribution_metadata():
    from importlib.metadata import version

    assert version("zfold-mbs") == __version__


@pytest.mark.slow  # builds a wheel: ~10-25 s
def test_non_editable_install_ships_the_cards(tmp_path):
    """Build the wheel (what `pip install .` installs), install it to a folder, run it from elsewhere."""
    wheels = tmp_path / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(REPO)],
                           capture_output=True, text=True, cwd=tmp_path)
    assert build.returncode == 0, build.stderr
    (whl,) = wheels.glob("zfold_mbs-*.whl")
    names = zipfile.ZipFile(whl).namelist()
    assert {f"zfold_mbs/models/{p.name}" for p in MODELS.glob("*.toml")} <= set(names)
    target = tmp_path / "site"
    zipfile.ZipFile(whl).extractall(target)  # a wheel install is an unpack (plus metadata and scripts)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(target), "PYTHONSAFEPATH": "1"}
    code = ("import sys, zfold_mbs; from zfold_mbs.app.cli import main; "
            "print(zfold_mbs.__file__); sys.exit(main(sys.argv[1:]))")
    run = subprocess.run([sys.executable, "-c", code, "check", "goland"], capture_output=True, text=True,
                         cwd=elsewhere, env=env)
    assert run.returncode == 0, run.stderr
    where, msg = run.stdout.splitlines()[:2]
    assert Path(where).is_relative_to(target) and msg.startswith("goland: ok")
