"""Model cards: TOML -> validated frozen dataclasses.

A model card describes a serial chain of flexible wing components joined by
chordwise fold hinges, the air, the reference configuration (structural-axis
offset eps_A of Eq. 17 and fold angle phi), the grids, the retained orders
(Eq. 23, 26, 27) and the flutter speed range. Every key, its unit and its
default are documented in ``docs/model-card.md``.

Validation is strict: unknown sections or keys, wrong types, missing
required keys and impossible values raise :class:`zfold_mbs.errors.InputError`
with one line naming the key, e.g. ``component[2].chord: must be > 0, got -0.1``
(components and hinges are numbered from 1, root to tip).

Public API
----------
load_card(path) -> Card         read and validate a TOML file
parse_card(data) -> Card        validate an already-parsed dict
Card.with_configuration(offset=..., fold_deg=...)   copy with a new (eps_A, phi)
Card.hinge_stiffness(k)         linear spring of hinge k [N m/rad] once J is known
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from zfold_mbs.errors import InputError

__all__ = [
    "Air",
    "Card",
    "Component",
    "Configuration",
    "Damping",
    "Flutter",
    "Grid",
    "Hinge",
    "Model",
    "Reduction",
    "load_card",
    "parse_card",
]

_REQUIRED = object()  # sentinel: key has no default
STRUCTURAL_BASES = ("auto", "family", "full")  # [reduction] structural_basis (zfold_mbs.structure.basis)


# ----------------------------------------------------------------------------
# dataclasses
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Model:
    """[model]: name and reference frequency f0 [Hz] (None: not a fold study)."""

    name: str
    reference_frequency_hz: float | None = None

    @property
    def omega0(self) -> float | None:
        """Reference circular frequency omega_0 = 2 pi f0 [rad/s], or None."""
        f0 = self.reference_frequency_hz
        return None if f0 is None else 2.0 * math.pi * f0


@dataclass(frozen=True)
class Air:
    """[air]: density [kg/m^3]; symmetry_plane mirrors the wing about the root plane y = 0."""

    density: float
    symmetry_plane: bool = True


@dataclass(frozen=True)
class Configuration:
    """[configuration]: structural-axis offset eps_A [chord fraction] (Eq. 17) and fold phi [deg]."""

    offset: float
    fold_deg: float

    @property
    def fold(self) -> float:
        """Fold angle phi [rad]."""
        return math.radians(self.fold_deg)

    @property
    def axis_chord_fraction(self) -> float:
        """Structural-axis chord position x_S / c = 0.25 - eps_A (from the leading edge)."""
        return 0.25 - self.offset


@dataclass(frozen=True)
class Component:
    """One [[component]] (root to tip). SI units; see docs/model-card.md.

    ``ea`` and ``ga`` are None when the card leaves them out: the structure
    builder then makes the beam effectively inextensible and shear-rigid.
    """

    length: float
    chord: float
    mass_per_length: float
    polar_inertia: float
    ei_out: float
    ei_in: float
    gj: float
    ea: float | None = None
    ga: float | None = None
    cg_offset: float = 0.0


@dataclass(frozen=True)
class Hinge:
    """One [[hinge]] between component k and k+1.

    Exactly one of ``stiffness`` [N m/rad] and ``frequency_ratio`` [-] is set;
    with frequency_ratio r_J the stiffness is k = (r_J omega_0)^2 J with J the
    inertia about the hinge axis of all outboard mass at phi = 0 (computed by
    the structure builder). ``cubic_stiffness`` kbar3 [N m/rad^3]: the hinge
    torque adds -beta kbar3 theta^3.
    """

    fold_sign: int
    stiffness: float | None = None
    frequency_ratio: float | None = None
    cubic_stiffness: float = 0.0


@dataclass(frozen=True)
class Damping:
    """[damping]: modal damping ratio zeta_s [-] of the reduced structural modes."""

    modal_ratio: float = 0.0


@dataclass(frozen=True)
class Grid:
    """[grid]: discretization per component and wake (wake_spacing = dx_w / c)."""

    beam_elements: int
    chord_panels: int
    wake_rows: int
    wake_spacing: float
    span_panels: int | None = None  # None -> equal to beam_elements (aligned, Sec. III B)

    @property
    def span_panels_per_component(self) -> int:
        """Spanwise panels per component (defaults to beam_elements)."""
        return self.beam_elements if self.span_panels is None else self.span_panels

    @property
    def wake_length(self) -> float:
        """Wake length L_w / c = wake_rows * wake_spacing [chords]."""
        return self.wake_rows * self.wake_spacing


@dataclass(frozen=True)
class Reduction:
    """[reduction]: retained structural order r_s, wake order r_w, vectors per family, structural basis.

    ``structural_order`` None keeps all 3 * vectors_per_family * n_components
    elastic vectors; ``wake_order`` None keeps the full explicit wake.
    ``structural_basis`` "family" is the paper's basis (Eq. 23, 27); "full" keeps
    every structural degree of freedom (``zfold_mbs.structure.basis``), without r_s;
    "auto" (what a TOML card without structural_basis, vectors_per_family and
    structural_order gets) is the family basis with as many vectors per family as
    the flutter-relevant frequencies need (``zfold_mbs.structure.accuracy``).
    """

    structural_order: int | None = None
    wake_order: int | None = None
    vectors_per_family: int = 1
    structural_basis: str = "family"


@dataclass(frozen=True)
class Flutter:
    """[flutter]: speed range [m/s] searched for the flutter boundary, sampled at speed_count points."""

    speed_min: float
    speed_max: float
    speed_count: int = 41


@dataclass(frozen=True)
class Card:
    """A validated model card. Change it with :meth:`with_configuration` or
    :func:`dataclasses.replace`; never mutate."""

    model: Model
    air: Air
    configuration: Configuration
    components: tuple[Component, ...]
    hinges: tuple[Hinge, ...]
    damping: Damping
    grid: Grid
    reduction: Reduction
    flutter: Flutter
    source: str = ""  # path the card was read from ("" for dicts)

    @property
    def n_components(self) -> int:
        return len(self.components)

    @property
    def n_elastic(self) -> int:
        """Number of elastic vectors available: 3 families x vectors_per_family x components
        (family basis), or 6 x beam_elements x components (full basis: every node coordinate)."""
        if self.reduction.structural_basis == "full":
            return 6 * self.grid.beam_elements * self.n_components
        return 3 * self.reduction.vectors_per_family * self.n_components

    @property
    def structural_order(self) -> int:
        """Retained elastic vectors r_s (hinge coordinates come on top)."""
        r = self.reduction.structural_order
        return self.n_elastic if r is None else r

    @property
    def total_length(self) -> float:
        """Sum of component lengths [m]."""
        return sum(c.length for c in self.components)

    def with_configuration(self, offset: float | None = None, fold_deg: float | None = None) -> "Card":
        """Copy of the card with a new structural-axis offset and/or fold angle [deg] (validated)."""
        conf = self.configuration
        new = Configuration(
            offset=conf.offset if offset is None else float(offset),
            fold_deg=conf.fold_deg if fold_deg is None else float(fold_deg),
        )
        _check_configuration(new, self.components)
        return dataclasses.replace(self, configuration=new)

    def with_hinge_stiffness(self, stiffness: float | list[float] | tuple[float, ...]) -> "Card":
        """Copy with explicit linear hinge stiffnesses [N m/rad] (one value for all, or one per hinge)."""
        values = [stiffness] * len(self.hinges) if isinstance(stiffness, (int, float)) else list(stiffness)
        if len(values) != len(self.hinges):
            raise InputError(f"hinge: expected {len(self.hinges)} stiffness values, got {len(values)}")
        hinges = []
        for i, (h, k) in enumerate(zip(self.hinges, values), start=1):
            _positive(f"hinge[{i}].stiffness", k)
            hinges.append(dataclasses.replace(h, stiffness=float(k), frequency_ratio=None))
        return dataclasses.replace(self, hinges=tuple(hinges))


# ----------------------------------------------------------------------------
# schema: section -> key -> (type, default)
# ----------------------------------------------------------------------------
_FLOAT = "float"
_INT = "int"
_BOOL = "bool"
_STR = "str"

_SCHEMA: dict[str, dict[str, tuple[str, Any]]] = {
    "model": {"name": (_STR, _REQUIRED), "reference_frequency_hz": (_FLOAT, None)},
    "air": {"density": (_FLOAT, _REQUIRED), "symmetry_plane": (_BOOL, True)},
    "configuration": {"offset": (_FLOAT, _REQUIRED), "fold_deg": (_FLOAT, _REQUIRED)},
    "component": {
        "length": (_FLOAT, _REQUIRED),
        "chord": (_FLOAT, _REQUIRED),
        "mass_per_length": (_FLOAT, _REQUIRED),
        "polar_inertia": (_FLOAT, _REQUIRED),
        "ei_out": (_FLOAT, _REQUIRED),
        "ei_in": (_FLOAT, _REQUIRED),
        "gj": (_FLOAT, _REQUIRED),
        "ea": (_FLOAT, None),
        "ga": (_FLOAT, None),
        "cg_offset": (_FLOAT, 0.0),
    },
    "hinge": {
        "fold_sign": (_INT, _REQUIRED),
        "stiffness": (_FLOAT, None),
        "frequency_ratio": (_FLOAT, None),
        "cubic_stiffness": (_FLOAT, 0.0),
    },
    "damping": {"modal_ratio": (_FLOAT, 0.0)},
    "grid": {
        "beam_elements": (_INT, _REQUIRED),
        "span_panels": (_INT, None),
        "chord_panels": (_INT, _REQUIRED),
        "wake_rows": (_INT, _REQUIRED),
        "wake_spacing": (_FLOAT, _REQUIRED),
    },
    "reduction": {
        "structural_order": (_INT, None),
        "wake_order": (_INT, None),
        "vectors_per_family": (_INT, 1),
        "structural_basis": (_STR, None),  # None: chosen below (auto unless the card sets an order)
    },
    "flutter": {"speed_min": (_FLOAT, _REQUIRED), "speed_max": (_FLOAT, _REQUIRED), "speed_count": (_INT, 41)},
}
_TABLES = ("model", "air", "configuration", "damping", "grid", "reduction", "flutter")
_ARRAYS = ("component", "hinge")
_OPTIONAL_SECTIONS = ("damping", "reduction", "hinge")


def _typed(where: str, kind: str, value: Any) -> Any:
    """Check the TOML type of one value; ints are accepted where floats are expected."""
    if kind == _FLOAT:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(f"{where}: expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(f"{where}: must be finite, got {value!r}")
        return value
    if kind == _INT:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{where}: expected an integer, got {value!r}")
        return value
    if kind == _BOOL:
        if not isinstance(value, bool):
            raise InputError(f"{where}: expected true or false, got {value!r}")
        return value
    if not isinstance(value, str):
        raise InputError(f"{where}: expected a string, got {value!r}")
    return value


def _read_table(prefix: str, section: str, table: Any) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise InputError(f"{prefix}: expected a table, got {table!r}")
    schema = _SCHEMA[section]
    for key in table:
        if key not in schema:
            raise InputError(f"{prefix}.{key}: unknown key (allowed: {', '.join(schema)})")
    out = {}
    for key, (kind, default) in schema.items():
        where = f"{prefix}.{key}"
        if key in table:
            out[key] = _typed(where, kind, table[key])
        elif default is _REQUIRED:
            raise InputError(f"{where}: missing required key")
        else:
            out[key] = default
    return out


def _positive(where: str, value: float | int | None) -> None:
    if value is not None and not value > 0:
        raise InputError(f"{where}: must be > 0, got {value}")


def _check_configuration(conf: Configuration, components: tuple[Component, ...]) -> None:
    if not 0.0 <= conf.fold_deg < 90.0:
        raise InputError(f"configuration.fold_deg: must lie in [0, 90) deg, got {conf.fold_deg}")
    # the structural axis must lie inside the chord: 0 <= 0.25 - eps_A <= 1
    if not -0.75 <= conf.offset <= 0.25:
        raise InputError(f"configuration.offset: must lie in [-0.75, 0.25] (axis inside the chord), got {conf.offset}")


# ----------------------------------------------------------------------------
# parsing
# ----------------------------------------------------------------------------
def parse_card(data: dict[str, Any], source: str = "") -> Card:
    """Validate a parsed TOML document and return a :class:`Card`.

    Parameters
    ----------
    data : dict
        The document as returned by ``tomllib.load``.
    source : str
        Where it came from (kept in ``Card.source`` for messages and results).

    Raises
    ------
    InputError
        One line naming the offending key.
    """
    if not isinstance(data, dict):
        raise InputError(f"card: expected a TOML document (table), got {type(data).__name__}")
    for section in data:
        if section not in _SCHEMA:
            raise InputError(f"{section}: unknown section (allowed: {', '.join(_SCHEMA)})")
    for section in _TABLES:
        if section not in data and section not in _OPTIONAL_SECTIONS:
            raise InputError(f"[{section}]: missing required section")
    tables = {s: _read_table(s, s, data.get(s, {})) for s in _TABLES}

    arrays: dict[str, list[dict[str, Any]]] = {}
    for section in _ARRAYS:
        raw = data.get(section, [])
        if not isinstance(raw, list):
            raise InputError(f"{section}: expected an array of tables [[{section}]], got {type(raw).__name__}")
        arrays[section] = [_read_table(f"{section}[{i}]", section, t) for i, t in enumerate(raw, start=1)]

    if not arrays["component"]:
        raise InputError("component: at least one [[component]] is required")
    components = []
    for i, c in enumerate(arrays["component"], start=1):
        for key in ("length", "chord", "mass_per_length", "polar_inertia", "ei_out", "ei_in", "gj", "ea", "ga"):
            _positive(f"component[{i}].{key}", c[key])
        if not -1.0 < c["cg_offset"] < 1.0:
            raise InputError(f"component[{i}].cg_offset: must lie in (-1, 1) chord, got {c['cg_offset']}")
        # the polar inertia about the structural axis contains the parallel-axis term m d^2
        md2 = c["mass_per_length"] * (c["cg_offset"] * c["chord"]) ** 2
        if not c["polar_inertia"] > md2:
            raise InputError(
                f"component[{i}].polar_inertia: must exceed mass_per_length*(cg_offset*chord)^2 = {md2:.6g}, "
                f"got {c['polar_inertia']}"
            )
        components.append(Component(**c))
    components = tuple(components)

    model = Model(**tables["model"])
    _positive("model.reference_frequency_hz", model.reference_frequency_hz)

    n_hinges = len(components) - 1
    if len(arrays["hinge"]) != n_hinges:
        raise InputError(
            f"hinge: expected {n_hinges} [[hinge]] (components - 1), got {len(arrays['hinge'])}"
        )
    hinges = []
    for i, h in enumerate(arrays["hinge"], start=1):
        if h["fold_sign"] not in (-1, 1):
            raise InputError(f"hinge[{i}].fold_sign: must be +1 or -1, got {h['fold_sign']}")
        if (h["stiffness"] is None) == (h["frequency_ratio"] is None):
            raise InputError(f"hinge[{i}].stiffness: give exactly one of stiffness and frequency_ratio")
        _positive(f"hinge[{i}].stiffness", h["stiffness"])
        _positive(f"hinge[{i}].frequency_ratio", h["frequency_ratio"])
        if h["frequency_ratio"] is not None and model.reference_frequency_hz is None:
            raise InputError(f"hinge[{i}].frequency_ratio: needs model.reference_frequency_hz")
        hinges.append(Hinge(**h))

    air = Air(**tables["air"])
    _positive("air.density", air.density)

    conf = Configuration(**tables["configuration"])
    _check_configuration(conf, components)

    damping = Damping(**tables["damping"])
    if not 0.0 <= damping.modal_ratio < 1.0:
        raise InputError(f"damping.modal_ratio: must lie in [0, 1), got {damping.modal_ratio}")

    grid = Grid(**tables["grid"])
    for key in ("beam_elements", "span_panels", "chord_panels", "wake_rows", "wake_spacing"):
        _positive(f"grid.{key}", getattr(grid, key))

    raw_red = data.get("reduction", {})
    if tables["reduction"]["structural_basis"] is None:
        # a card that names no structural order gets the accurate default (docs/structure-basis.md)
        chose = "vectors_per_family" in raw_red or "structural_order" in raw_red
        tables["reduction"]["structural_basis"] = "family" if chose else "auto"
    red = Reduction(**tables["reduction"])
    _positive("reduction.vectors_per_family", red.vectors_per_family)
    if red.structural_basis not in STRUCTURAL_BASES:
        raise InputError(f"reduction.structural_basis: must be one of {', '.join(map(repr, STRUCTURAL_BASES))}, "
                         f"got {red.structural_basis!r}")
    if red.structural_basis == "full" and red.structural_order is not None:
        raise InputError(f"reduction.structural_order: not used with structural_basis = 'full' (it keeps every "
                         f"structural degree of freedom); remove it, got {red.structural_order}")
    if red.structural_basis == "auto" and ("structural_order" in raw_red or "vectors_per_family" in raw_red):
        key = "structural_order" if "structural_order" in raw_red else "vectors_per_family"
        raise InputError(f"reduction.{key}: not used with structural_basis = 'auto' (it chooses the vectors per "
                         f"family itself); remove it or set structural_basis = 'family'")
    n_elastic = 3 * red.vectors_per_family * len(components)
    if red.structural_order is not None and not 1 <= red.structural_order <= n_elastic:
        raise InputError(
            f"reduction.structural_order: must lie in [1, {n_elastic}] (3 x vectors_per_family x components), "
            f"got {red.structural_order}"
        )
    if red.wake_order is not None and not 1 <= red.wake_order <= grid.wake_rows * grid.span_panels_per_component * len(components):
        raise InputError(f"reduction.wake_order: must lie in [1, number of wake states], got {red.wake_order}")
    if red.vectors_per_family * 2 > grid.beam_elements:
        raise InputError(
            f"reduction.vectors_per_family: {red.vectors_per_family} vectors per family need at least "
            f"{2 * red.vectors_per_family} beam elements, grid.beam_elements is {grid.beam_elements}"
        )

    flutter = Flutter(**tables["flutter"])
    _positive("flutter.speed_min", flutter.speed_min)
    if not flutter.speed_max > flutter.speed_min:
        raise InputError(f"flutter.speed_max: must exceed speed_min = {flutter.speed_min}, got {flutter.speed_max}")
    if flutter.speed_count < 2:
        raise InputError(f"flutter.speed_count: must be >= 2, got {flutter.speed_count}")

    return Card(
        model=model,
        air=air,
        configuration=conf,
        components=components,
        hinges=tuple(hinges),
        damping=damping,
        grid=grid,
        reduction=red,
        flutter=flutter,
        source=source,
    )


def load_card(path: str | Path) -> Card:
    """Read and validate a TOML model card.

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    InputError
        The TOML is malformed or a key is unknown, missing, mistyped or impossible.
    """
    path = Path(path)
    with path.open("rb") as fh:
        try:
            data = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{path}: not valid TOML: {str(exc).splitlines()[0]}") from None
    return parse_card(data, source=str(path))
