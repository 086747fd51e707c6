"""The one-way dependency rule and the public faces (docs/architecture.md).

``aero`` and ``analyses`` must never import ``zfold_mbs`` or ``exudyn`` (a reader
can test the UVLM or the normal form alone), and each package's ``__all__``
names must resolve. Checked on the source (AST), so a lazy import inside a
function counts as well.
"""
import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _imported_roots(path: Path) -> set[str]:
    roots = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            roots.add(node.module.split(".")[0])
    return roots


@pytest.mark.parametrize("package", ["aero", "analyses"])
def test_generic_packages_do_not_import_the_plugin(package):
    offenders = {str(p.relative_to(ROOT)): sorted(_imported_roots(p) & {"zfold_mbs", "exudyn"})
                 for p in (ROOT / package).rglob("*.py")}
    assert {k: v for k, v in offenders.items() if v} == {}


@pytest.mark.parametrize("package", ["aero", "analyses", "zfold_mbs"])
def test_public_names_resolve_and_ship_typing_marker(package):
    mod = importlib.import_module(package)
    missing = [n for n in mod.__all__ if getattr(mod, n, None) is None]
    assert missing == []
    assert (ROOT / package / "py.typed").is_file()


def test_importing_the_plugin_loads_neither_exudyn_nor_pyplot():
    # lazy public names: `import zfold_mbs` must stay light, and no module may select a
    # matplotlib backend or import pyplot (figures go through zfold_mbs.figures)
    code = ("import sys, zfold_mbs, zfold_mbs.flutter.plots, zfold_mbs.studies.map_figures; "
            "print(int('exudyn' in sys.modules), int('matplotlib.pyplot' in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.split() == ["0", "0"]
