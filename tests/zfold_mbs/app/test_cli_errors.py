"""Every input error is one line and exit 2; every internal failure one line and exit 3.

The input cases are the ones a new user meets (a directory, an empty, binary or
non-UTF-8 card, an output folder shadowed by a file, nan/inf option values);
the internal failure is a real Exudyn stop: the pre-step user function fails
at a chosen step, Exudyn terminates SolveDynamic, and the run must keep its
histories up to that step and mark them ``completed: false``.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.app.cli import main

MODELS = Path(__file__).resolve().parents[3] / "models"
GOLAND = str(MODELS / "goland.toml")
BASELINE = str(MODELS / "zfold_baseline.toml")


def _run(argv, capsys):
    # the error lines; a warning (e.g. the Goland card's speeds above Mach 0.3) is a line of its own
    rc = main(argv)
    err = [line for line in capsys.readouterr().err.strip().splitlines() if ": warning: " not in line]
    return rc, err


@pytest.fixture
def bad_cards(tmp_path):
    (tmp_path / "empty.toml").write_text("")
    (tmp_path / "latin1.toml").write_bytes('[model]\nname = "Flügel"\n'.encode("latin-1"))
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "folder.toml").mkdir()
    return tmp_path


@pytest.mark.parametrize("command", ["check", "modes", "flutter"])
@pytest.mark.parametrize("name, text", [("empty.toml", "empty model card"), ("latin1.toml", "not a UTF-8"),
                                        ("binary.toml", "not a UTF-8"), ("folder.toml", "is a directory"),
                                        ("missing.toml", "file not found")])
def test_unusable_card_is_one_line_exit_2(command, name, text, bad_cards, capsys):
    rc, err = _run([command, str(bad_cards / name)], capsys)
    assert rc == 2 and len(err) == 1
    assert text in err[0] and name in err[0]


@pytest.mark.parametrize("argv, option", [
    (["flutter", GOLAND, "--out", "{file}/sub"], "--out"),
    (["flutter", GOLAND, "--out", "{file}"], "--out"),
    (["simulate", BASELINE, "--speed", "3", "--duration", "1", "--out", "{file}/d"], "--out"),
    (["flutter-map", BASELINE, "--out", "{file}"], "--out"),
    (["reproduce", "--out", "{file}"], "--out"),
    (["reproduce", "--out", "{dir}", "--workers", "0"], "--workers"),
    (["modes", GOLAND, "--offset", "nan"], "--offset"),
    (["flutter", GOLAND, "--fold", "inf"], "--fold"),
    (["simulate", BASELINE, "--speed", "3", "--duration=-inf", "--out", "{dir}"], "--duration"),
    (["simulate", BASELINE, "--speed", "3", "--duration", "1", "--alpha-deg", "nan", "--out", "{dir}"],
     "--alpha-deg"),
    (["flutter-map", BASELINE, "--switch-tol", "nan", "--out", "{dir}"], "--switch-tol"),
])
def test_bad_option_or_output_path_is_one_line_exit_2(argv, option, tmp_path, capsys):
    shadow = tmp_path / "a_file"
    shadow.write_text("not a folder")
    argv = [a.format(file=shadow, dir=tmp_path / "out") for a in argv]
    rc, err = _run(argv, capsys)
    assert rc == 2 and len(err) == 1 and option in err[0]
    assert shadow.read_text() == "not a folder"  # nothing was written over it
    assert not (tmp_path / "out").exists()       # rejected before any work


def test_internal_failure_is_one_line_exit_3_and_debug_shows_the_traceback(monkeypatch, capsys):
    import zfold_mbs.app.commands.check as check

    def broken(path):
        raise ZeroDivisionError("float division by zero\nsecond line")

    monkeypatch.setattr(check, "load_card", broken)
    rc, err = _run(["check", GOLAND], capsys)
    assert rc == 3 and len(err) == 1
    assert "internal error" in err[0] and "ZeroDivisionError" in err[0] and "--debug" in err[0]
    with pytest.raises(ZeroDivisionError):
        main(["--debug", "check", GOLAND])
    with pytest.raises(ZeroDivisionError):
        main(["check", GOLAND, "--debug"])


def test_solver_failure_keeps_partial_histories_exit_3(monkeypatch, tmp_path, capsys):
    # a real Exudyn stop: the aerodynamic step of the pre-step user function fails at its 4th
    # call, the pre-step returns False and Exudyn terminates SolveDynamic
    from zfold_mbs.plugin.force_element import UVLMForceElement

    calls = {"n": 0}
    step = UVLMForceElement.step

    def failing(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 4:
            raise FloatingPointError("wake blew up")
        return step(self, *a, **k)

    monkeypatch.setattr(UVLMForceElement, "step", failing)
    out = tmp_path / "run"
    rc, err = _run(["simulate", BASELINE, "--speed", "3", "--duration", "0.2", "--frames", "0", "--quiet",
                    "--out", str(out)], capsys)
    assert rc == 3 and len(err) == 1
    assert "step 3 of" in err[0] and "wake blew up" in err[0] and "completed: false" in err[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["completed"] is False and "step 3" in summary["failure"]
    data = np.loadtxt(out / "histories.csv", delimiter=",", skiprows=1)
    # steps 0, 1, 2 were recorded (t = 0, dt, 2 dt; dt = wake_spacing * chord / U)
    dt = 0.30 * 0.18 / 3.0
    np.testing.assert_allclose(data[:, 0], [0.0, dt, 2 * dt], rtol=1e-12, atol=1e-15)
    assert summary["duration_s"] == pytest.approx(2 * dt, rel=1e-12)


def test_speed_above_the_incompressible_range_warns_in_one_line(tmp_path, capsys):
    # Mach 0.3 at the card's speed of sound (ISA 340.29 m/s unless the card states one)
    rc = main(["aero", GOLAND, "--alpha-deg", "2", "--speed", "150"])
    lines = capsys.readouterr().err.strip().splitlines()
    assert rc == 0 and len(lines) == 1 and lines[0].startswith("zfold aero: warning: --speed 150 m/s is Mach 0.441")
    assert main(["aero", GOLAND, "--alpha-deg", "2", "--speed", "100"]) == 0  # Mach 0.294: no warning
    assert capsys.readouterr().err == ""
    # a stated speed of sound moves the limit: 100 m/s at 300 m/s is Mach 0.333
    card = tmp_path / "slow_sound.toml"
    card.write_text(Path(GOLAND).read_text().replace("[air]\n", "[air]\nspeed_of_sound = 300.0\n", 1))
    assert main(["aero", str(card), "--alpha-deg", "2", "--speed", "100"]) == 0
    assert "is Mach 0.333 (air.speed_of_sound = 300 m/s)" in capsys.readouterr().err
    # without --speed the card's flutter range counts: Goland sweeps up to 200 m/s
    assert main(["check", GOLAND]) == 0
    assert "flutter.speed_max = 200 m/s is Mach 0.588" in capsys.readouterr().err


def test_a_run_that_would_take_hours_is_refused_up_front(tmp_path, capsys):
    # 0.1 s at 1e9 m/s: dt = wake_spacing * chord / U, the step count ceil(0.1 / dt)
    from zfold_mbs.card import load_card

    card = load_card(BASELINE)
    steps = int(np.ceil(0.1 / (card.grid.wake_spacing * card.components[0].chord / 1e9) - 1e-9))
    rc, err = _run(["simulate", BASELINE, "--speed", "1e9", "--duration", "0.1", "--out", str(tmp_path / "o")],
                   capsys)
    assert rc == 2 and len(err) == 1 and f"takes {steps:.3g} structural steps" in err[0] and "--max-steps" in err[0]
    assert not (tmp_path / "o").exists()
