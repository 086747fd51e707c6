"""The one-way dependency rule and the public faces (docs/architecture.md).

``aero`` and ``analyses`` must never import ``zfold_mbs`` or ``exudyn`` (a reader
can test the UVLM or the normal form alone), the rooms of ``zfold_mbs`` import
only rooms below them (``LAYERS``), and each package's ``__all__`` names must
resolve. Checked on the source (AST, every import statement, also those inside
functions), so a lazy import counts as well.
"""
import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: the layer order of docs/architecture.md, bottom first: a module may import its own room and
#: the rooms of lower layers, never a room of its own layer or above
LAYERS = [
    ("aero", "analyses"),
    ("zfold_mbs.core",),           # CORE below: errors, io, rotations, figures, card, cards, report
    ("zfold_mbs.plugin",),         # what any user's Exudyn model needs
    ("zfold_mbs.structure",),      # the card's Exudyn beams and hinges, linearization, basis
    ("zfold_mbs.coupling",),       # the card wing: surfaces, geometry, primitives
    ("zfold_mbs.flutter",),
    ("zfold_mbs.simulation",),
    ("zfold_mbs.studies", "zfold_mbs.bifurcation"),
    ("zfold_mbs.nonlinear",),
    ("zfold_mbs.app",),
    ("zfold_mbs.top",),            # zfold_mbs/api.py and the package's own names (zfold_mbs/__init__.py)
]
CORE = ("errors", "io", "rotations", "figures", "card", "cards", "report")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str) -> bool:
    base = ROOT.joinpath(*name.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def _imports(path: Path):
    """(line, imported module) of every import in `path`, at any depth; ``from pkg import name``
    names the submodule pkg.name when there is one, else pkg."""
    this = _module_name(path)
    package = this if path.name == "__init__.py" else this.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                if base == "zfold_mbs" and alias.name == "__version__":
                    yield node.lineno, "zfold_mbs.errors"   # package metadata, defined with no import
                else:
                    yield node.lineno, sub if _is_module(sub) else base


def _room(module: str) -> str | None:
    """The room of a module of aero, analyses or zfold_mbs (None for any other package)."""
    parts = module.split(".")
    if parts[0] in ("aero", "analyses"):
        return parts[0]
    if parts[0] != "zfold_mbs":
        return None
    if len(parts) == 1 or parts[1] == "api":
        return "zfold_mbs.top"
    if parts[1] in CORE:
        return "zfold_mbs.core"
    return f"zfold_mbs.{parts[1]}"


LEVEL = {room: level for level, rooms in enumerate(LAYERS) for room in rooms}


def _climbing_imports() -> list[str]:
    """Every import of a room at or above its importer's layer, as 'path:line room -> module (room)'."""
    found = []
    for package in ("aero", "analyses", "zfold_mbs"):
        for path in sorted((ROOT / package).rglob("*.py")):
            src = _room(_module_name(path))
            for line, module in _imports(path):
                dst = _room(module)
                if dst is not None and dst != src and LEVEL[dst] >= LEVEL[src]:
                    found.append(f"{path.relative_to(ROOT)}:{line} {src} -> {module} ({dst})")
    return sorted(set(found))


def test_every_module_lives_in_a_room_of_the_layer_order():
    rooms = {_room(_module_name(p)) for pkg in ("aero", "analyses", "zfold_mbs") for p in (ROOT / pkg).rglob("*.py")}
    assert rooms - set(LEVEL) == set()


def test_no_room_imports_a_room_of_its_own_layer_or_above():
    assert _climbing_imports() == []


def test_the_layer_check_sees_imports_inside_functions(tmp_path, monkeypatch):
    # a function-local upward import (plugin -> app) and a relative one (plugin -> coupling) are found
    pkg = tmp_path / "zfold_mbs"
    (pkg / "plugin").mkdir(parents=True)
    (pkg / "app").mkdir()
    (pkg / "coupling").mkdir()
    for f in ("__init__.py", "plugin/__init__.py", "app/__init__.py", "app/pipeline.py", "coupling/__init__.py",
              "coupling/geometry.py", "errors.py"):
        (pkg / f).write_text("")
    (pkg / "plugin" / "x.py").write_text("from zfold_mbs.errors import InputError\n"
                                         "def f():\n    from zfold_mbs.app.pipeline import Stage\n"
                                         "    from ..coupling import geometry\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    assert [s.split(" ", 1)[1] for s in _climbing_imports()] == [
        "zfold_mbs.plugin -> zfold_mbs.app.pipeline (zfold_mbs.app)",
        "zfold_mbs.plugin -> zfold_mbs.coupling.geometry (zfold_mbs.coupling)"]


@pytest.mark.parametrize("package", ["aero", "analyses"])
def test_generic_packages_do_not_import_the_plugin(package):
    offenders = {str(p.relative_to(ROOT)): sorted({m.split(".")[0] for _, m in _imports(p)} & {"zfold_mbs", "exudyn"})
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
