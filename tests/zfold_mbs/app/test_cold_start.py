"""The cold-start import rule of the `zfold` command line.

``zfold --version``, ``zfold --help`` and ``zfold COMMAND --help`` build the whole
argument parser; they must import none of the numerical stack (numpy, scipy,
numba, Exudyn, matplotlib, dask), so they answer in the time of the interpreter's
start. A command imports what it uses when it runs. Checked in a fresh
interpreter per case through ``sys.modules`` (not a timing).
"""
import subprocess
import sys
from pathlib import Path

import pytest

from zfold_mbs.app.cli import build_parser

ROOT = Path(__file__).resolve().parents[3]
HEAVY = ("numpy", "scipy", "numba", "exudyn", "matplotlib", "dask", "distributed", "tqdm")

_PROBE = """
import contextlib, io, sys
from zfold_mbs.app.cli import main
for argv in {argvs!r}:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        try:
            main(argv)
        except SystemExit:
            pass
print(" ".join(sorted({{m.split(".")[0] for m in sys.modules}} & set({heavy!r}))) or "-")
"""


def _heavy_modules_after(*argvs: list[str]) -> str:
    """The heavy packages in sys.modules of a fresh interpreter after main(argv) for each argv."""
    code = _PROBE.format(argvs=list(argvs), heavy=HEAVY)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return out.stdout.strip()


def _commands() -> list[str]:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sorted(sub.choices)


def test_the_command_list_is_complete():
    # the rule below must see every command: at least the ones the README lists
    assert {"flutter", "flutter-map", "simulate", "reproduce", "aero", "branches", "normal-form",
            "orbits", "export", "sweep", "verify", "double-hopf", "calibrate", "modes", "check",
            "cards"} <= set(_commands())


@pytest.mark.parametrize("argv", [["--version"], ["--help"]])
def test_version_and_help_import_no_numerics(argv):
    assert _heavy_modules_after(argv) == "-"


def test_every_command_help_imports_no_numerics():
    # all --help calls in one interpreter: a heavy import by any command's arguments shows up
    assert _heavy_modules_after(*[[name, "--help"] for name in _commands()]) == "-"


def test_the_probe_sees_a_heavy_import():
    # the rule can fail: a command that runs (here `zfold aero`, which needs the UVLM) does
    # import numpy, and the probe reports it
    assert "numpy" in _heavy_modules_after(["aero", "goland", "--alpha-deg", "2", "--speed", "50"]).split()


def test_a_command_imports_what_it_uses():
    # `zfold check` validates a card: no numerics at all. `zfold flutter goland` (no --out: no
    # figures) needs numpy, scipy and Exudyn, but not numba (its Goland-sized operators are below
    # aero.influence.COMPILED_MIN_PAIRS), matplotlib, dask or tqdm
    assert _heavy_modules_after(["check", "goland"]) == "-"
    assert _heavy_modules_after(["flutter", "goland"]).split() == ["exudyn", "numpy", "scipy"]
