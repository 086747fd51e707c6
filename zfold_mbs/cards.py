"""Model cards shipped with the package, found by name (``zfold cards``; ``load_card("goland")``).

The cards live in the repository's ``models/`` folder (the path the README and
docs use); the package ships the same files as ``zfold_mbs/models`` (a symlink
to ``../models`` in the source tree, real files in a built wheel), so after a
plain ``pip install .`` every command finds them through
``importlib.resources`` from any directory. A card argument that is not an
existing file is looked up here by name, with or without ``.toml``.

Public API
----------
shipped_cards() -> dict[str, Path]     name -> path of every shipped card
find_card(name) -> Path                path of a shipped card (FileNotFoundError naming the choices)
describe(path) -> str                  the first comment line of a card (its one-line description)
"""
from __future__ import annotations

import errno
import os
from importlib import resources
from pathlib import Path

__all__ = ["describe", "find_card", "shipped_cards"]


def _folder() -> Path:
    return Path(str(resources.files("zfold_mbs") / "models"))


def shipped_cards() -> dict[str, Path]:
    """Name (file stem) -> path of every card shipped with the package, sorted by name."""
    folder = _folder()
    if not folder.is_dir():
        return {}
    return {p.stem: p for p in sorted(folder.glob("*.toml"))}


def find_card(name: str | Path) -> Path:
    """Path of the shipped card `name` ('goland', 'goland.toml'); FileNotFoundError if there is none."""
    text = str(name)
    stem = text[:-5] if text.endswith(".toml") else text
    cards = shipped_cards()
    if stem in cards and Path(text).name == text:  # a bare name, not a missing path like dir/goland.toml
        return cards[stem]
    if Path(text).name != text:
        raise FileNotFoundError(errno.ENOENT, os.strerror(errno.ENOENT), text)
    raise FileNotFoundError(errno.ENOENT, f"and no shipped card named {stem!r}: shipped are "
                            f"{', '.join(cards) or 'none'} (`zfold cards`)", text)


def describe(path: str | Path) -> str:
    """First comment line of a card file (without '#'), or '' if it starts with no comment."""
    for line in Path(path).read_text().splitlines():
        s = line.strip()
        if not s:
            continue
        return s.lstrip("#").strip() if s.startswith("#") else ""
    return ""
