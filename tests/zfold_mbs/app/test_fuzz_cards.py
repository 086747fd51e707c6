"""Property-based robustness: generated and mutated model cards through `check`, `modes`, `flutter`.

Never a traceback: every card either passes `zfold check` (exit 0, one line) or
is rejected in one line naming the file, section or key (exit 2); a card that
passes gives finite natural frequencies and either a finite flutter speed inside
its speed range with finite residuals or the result "no crossing in the range"
(null speed), exit 0. Extreme but admitted values (a hinge 1e-9 as stiff as the
beams) may instead be refused in one line by the structural model's
positive-definiteness guard (``structure: not positive definite``, exit 2),
never turned into a clipped zero frequency; a reduced-wake study of a card without
``reduction.wake_order`` is refused in one line). An exit code 3 (internal failure) on a valid card, or a
Python traceback (pytest sees the exception), fails the test.

The generator draws small valid cards (1 to 3 components, 2 to 3 beam
elements, coarse lattices, so a flutter study takes a fraction of a second)
around plausible wing properties and then applies 0 to 3 mutations: delete a
key or section, set a key to an odd value (zero, negative, nan, inf, huge,
a string, a list, a table, a boolean), add an unknown key, drop or add a
hinge. Runs are derandomized (the same cards every run); the slow variant
draws ten times as many.
"""
import io
import json
import math
from contextlib import redirect_stdout

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from zfold_mbs.app.cli import main  # noqa: E402

ODD = [0, -1, -0.5, 1e-300, 1e300, 2**70, math.nan, math.inf, -math.inf, "x", "", True, False, [], [1.0], {},
       {"a": 1}]


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(v)


def to_toml(doc: dict) -> str:
    """TOML text of a card document (tables, arrays of tables, scalars, inline arrays/tables)."""
    lines = []
    for section, body in doc.items():
        if isinstance(body, list) and body and all(isinstance(t, dict) for t in body):
            for t in body:
                lines.append(f"[[{section}]]")
                lines += [f"{k} = {_value(v)}" for k, v in t.items()]
        elif isinstance(body, dict):
            lines.append(f"[{section}]")
            lines += [f"{k} = {_value(v)}" for k, v in body.items()]
        else:
            lines.insert(0, f"{section} = {_value(body)}")
    return "\n".join(lines) + "\n"


@st.composite
def valid_cards(draw):
    n = draw(st.integers(1, 3))
    f = lambda lo, hi: draw(st.floats(lo, hi, allow_nan=False, allow_infinity=False))  # noqa: E731
    comps = []
    chord = f(0.1, 0.4)  # one chord for the whole wing (a card rule)
    for _ in range(n):
        m, cg = f(0.5, 5.0), f(-0.2, 0.2)
        rg = f(0.2, 0.4) * chord
        ei = f(0.5, 50.0)
        comp = {"length": f(0.3, 1.5), "chord": chord, "mass_per_length": m,
                "polar_inertia": m * (rg**2 + (cg * chord) ** 2), "ei_out": ei, "ei_in": ei * f(10.0, 100.0),
                "gj": f(0.5, 10.0), "cg_offset": cg}
        comps.append(comp)
    hinges = []
    for k in range(n - 1):
        h = {"fold_sign": draw(st.sampled_from([1, -1]))}
        if draw(st.booleans()):
            h["frequency_ratio"] = f(0.8, 1.5)
        else:
            h["stiffness"] = f(0.5, 20.0)
        hinges.append(h)
    elements = draw(st.integers(2, 3))
    doc = {
        "model": {"name": "fuzz", "reference_frequency_hz": f(1.0, 6.0)},
        "air": {"density": f(0.5, 1.3), "symmetry_plane": draw(st.booleans())},
        "configuration": {"offset": f(-0.35, -0.05), "fold_deg": f(0.0, 60.0) if n > 1 else 0.0},
        "component": comps,
        "damping": {"modal_ratio": f(0.0, 0.02)},
        "grid": {"beam_elements": elements, "span_panels": elements, "chord_panels": draw(st.integers(2, 3)),
                 "wake_rows": draw(st.integers(4, 8)), "wake_spacing": f(0.4, 0.8)},
        "reduction": {"wake_order": draw(st.integers(2, 4)), "vectors_per_family": 1},
        "flutter": {"speed_min": f(0.5, 3.0), "speed_max": f(8.0, 20.0), "speed_count": draw(st.integers(6, 12))},
    }
    if hinges:
        doc["hinge"] = hinges
    return doc


@st.composite
def mutated_cards(draw):
    doc = draw(valid_cards())
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["delete", "odd", "unknown", "section", "hinge"]))
        section = draw(st.sampled_from(sorted(doc)))
        body = doc[section]
        table = draw(st.sampled_from(body)) if isinstance(body, list) and body else body
        if kind == "section":
            del doc[section]
        elif kind == "hinge":
            doc["hinge"] = doc.get("hinge", [])[:-1] if draw(st.booleans()) else \
                doc.get("hinge", []) + [{"fold_sign": 1, "stiffness": 1.0}]
        elif isinstance(table, dict) and table:
            key = draw(st.sampled_from(sorted(table)))
            if kind == "delete":
                del table[key]
            elif kind == "odd":
                table[key] = draw(st.sampled_from(ODD))
            else:
                table[key + "_x"] = 1.0
    return doc


def _cli(argv):
    import contextlib

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    # the error lines; a warning (speeds above Mach 0.3) is a line of its own
    return rc, out.getvalue(), [line for line in err.getvalue().strip().splitlines() if ": warning: " not in line]


def _check_card(doc, tmp_path_factory):
    path = tmp_path_factory.mktemp("card") / "card.toml"
    path.write_text(to_toml(doc))
    rc, out, err = _cli(["check", str(path)])
    assert rc in (0, 2), (rc, err)
    if rc == 2:
        assert len(err) == 1 and err[0].startswith("zfold check: error: "), err
        return None
    assert len(out.strip().splitlines()) == 1 and ": ok (" in out
    return path


def _modes_and_flutter(path, doc):
    rc, out, err = _cli(["modes", str(path), "--json"])
    if rc == 2:  # the computed guard: a structure that double precision cannot resolve, in one line
        assert len(err) == 1 and err[0].startswith("zfold modes: error: structure: "), err
        return
    assert rc == 0, (rc, err)
    modes = json.loads(out)
    for key in ("full_order_hz", "reduced_hz"):
        assert modes[key] and all(math.isfinite(x) and x > 0 for x in modes[key]), modes
    rc, out, err = _cli(["flutter", str(path), "--json"])
    if "wake_order" not in doc.get("reduction", {}):  # the reduced study needs r_w: one line, exit 2
        assert rc == 2 and len(err) == 1 and "reduction.wake_order" in err[0], (rc, err)
        return
    assert rc == 0, (rc, err)
    res = json.loads(out)
    speed = res["flutter_speed_m_s"]
    if speed is not None:   # a crossing inside the speed range, with a finite frequency
        fl = doc["flutter"]
        assert fl["speed_min"] <= speed <= fl["speed_max"] and math.isfinite(res["flutter_frequency_rad_s"])
    assert all(v is not None and math.isfinite(v) for v in res["residuals"].values()), res["residuals"]


COMMON = dict(deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                     HealthCheck.data_too_large])


@settings(max_examples=200, **COMMON)
@given(doc=mutated_cards())
def test_mutated_cards_check_in_one_line(doc, tmp_path_factory):
    _check_card(doc, tmp_path_factory)


@settings(max_examples=40, **COMMON)
@given(doc=mutated_cards())
def test_generated_cards_through_modes_and_flutter(doc, tmp_path_factory):
    path = _check_card(doc, tmp_path_factory)
    if path is not None:
        _modes_and_flutter(path, doc)


@pytest.mark.slow
@settings(max_examples=200, **COMMON)
@given(doc=mutated_cards())
def test_many_generated_cards_through_modes_and_flutter(doc, tmp_path_factory):
    path = _check_card(doc, tmp_path_factory)
    if path is not None:
        _modes_and_flutter(path, doc)
