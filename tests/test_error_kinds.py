"""Honest exit codes: a numerical failure is never reported as an input error.

The CLI maps ``InputError``/``AnalysisInputError``/``AeroInputError`` to exit 2
("your input is wrong") and ``SolverError``/``AnalysisFailure`` to exit 3 ("a
computation failed on valid input"). Checked on the sources (AST): no input-error
raise carries a message about convergence or divergence, and no bare
``RuntimeError`` is raised (it would print as an anonymous internal error).
Then one real Newton failure, through the CLI's own mapping.
"""
import ast
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
FAILURE_WORDS = ("not converge", "diverged", "stopped oscillating")  # ("static divergence" is physics)


def _raises(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call):
            f = node.exc.func
            name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
            text = ""
            if node.exc.args:
                a = node.exc.args[0]
                parts = a.values if isinstance(a, ast.JoinedStr) else [a]
                text = "".join(p.value for p in parts if isinstance(p, ast.Constant) and isinstance(p.value, str))
            yield name, text, node.lineno


def _sources():
    return [p for pkg in ("aero", "analyses", "zfold_mbs") for p in (ROOT / pkg).rglob("*.py")]


def test_no_input_error_reports_a_failed_iteration():
    bad = [f"{p.relative_to(ROOT)}:{line}: {name}({text[:50]!r})" for p in _sources()
           for name, text, line in _raises(p)
           if name.endswith("InputError") and any(w in text.lower() for w in FAILURE_WORDS)]
    assert bad == []


def test_no_bare_runtime_error():
    bad = [f"{p.relative_to(ROOT)}:{line}" for p in _sources() for name, _, line in _raises(p)
           if name == "RuntimeError"]
    assert bad == []


def test_the_scan_sees_an_input_error_about_convergence(tmp_path):
    # the rule can fail: a raise of the old kind is found
    src = tmp_path / "m.py"
    src.write_text('def f(U):\n    raise AnalysisInputError(f"Newton did not converge at U={U}")\n')
    assert [(n, t) for n, t, _ in _raises(src)] == [("AnalysisInputError", "Newton did not converge at U=")]


def test_a_targeted_newton_that_fails_is_an_analysis_failure_and_exit_3(monkeypatch, capsys):
    from analyses.errors import AnalysisFailure
    from zfold_mbs.app.cli import main
    from zfold_mbs.card import load_card
    from zfold_mbs.cards import find_card
    from zfold_mbs.coupling.primitives import coupled_model
    from analyses.eigen import TargetedSolver

    cm = coupled_model(load_card(find_card("goland")))
    solver = TargetedSolver(cm.primitives())
    with pytest.raises(AnalysisFailure, match="did not converge"):  # one Newton step cannot reach 1e-12
        solver.solve(150.0, np.array([1j * 60.0]), maxiter=1)

    def failing(args):
        raise AnalysisFailure("neutral-speed iteration for branch 0 did not converge near U=160")

    monkeypatch.setattr("zfold_mbs.app.commands.check.run", failing)
    rc = main(["check", str(ROOT / "models" / "zfold_baseline.toml")])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 3 and err == ["zfold check: failed: neutral-speed iteration for branch 0 did not converge near "
                               "U=160 (--debug shows the traceback)"]
