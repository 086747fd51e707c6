"""Branch figures (paper Sec. IV B-C, Figs. 9-12): the data behind the figures.

One run of ``branch_figures`` on the baseline card at two fold angles of the
-0.25 slice (a few seconds) is shared by the tests.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from zfold_mbs.card import load_card
from zfold_mbs.errors import InputError
from zfold_mbs.studies.branch_figures import (
    GROUPS,
    branch_figures,
    element_energy_density,
    fix_phase,
    folds_around_switches,
    root_locus_data,
    shares_data,
    vg_vf_data,
)

CARD = Path(__file__).resolve().parents[3] / "models" / "zfold_baseline.toml"
FOLDS = (6.25, 12.5)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("branches")
    return branch_figures(load_card(CARD), out, folds_deg=FOLDS), out


def test_stars_are_the_neutral_roots_on_the_tracked_loci(run):
    res, _ = run
    for st in res.studies:
        d = root_locus_data(st)
        assert d["controlling"] in d["neutral"]
        for lab, p in d["neutral"].items():
            # refined neutral root: Re lam = 0 to the Newton tolerance (xtol 1e-13 on U, |lam| ~ 1)
            assert abs(p["re"]) <= 1e-8 * p["im"]
            br = next(b for b in d["branches"] if b["label"] == lab)
            # the star lies on its tracked polyline: Im lam interpolated where Re lam changes sign
            k = next(k for k in range(br["re"].size - 1) if br["re"][k] < 0 <= br["re"][k + 1])
            t = -br["re"][k] / (br["re"][k + 1] - br["re"][k])
            im = br["im"][k] + t * (br["im"][k + 1] - br["im"][k])
            # chord of a smooth locus over one sweep step: curvature error well below 1 %
            assert im == pytest.approx(p["im"], rel=1e-2)
            g = next(b for b in vg_vf_data(st)["branches"] if b["label"] == lab)["g"]
            assert g[k] < 0 <= g[k + 1]  # Eq. (32): the V-g curve changes sign in the same interval


def test_shares_sum_to_one_over_the_paper_groups(run):
    res, _ = run
    for st in res.studies:
        d = shares_data(st)
        assert tuple(d["participation"]) == GROUPS
        assert tuple(d["energy"]) == GROUPS[:-1]
        assert sum(d["participation"].values()) == pytest.approx(1.0, abs=1e-12)
        assert sum(d["energy"].values()) == pytest.approx(1.0, abs=1e-12)
        assert d["label"] == st.controlling_label
        assert d["vstar"] == pytest.approx(st.flutter_speed_vstar, rel=1e-12)


def test_element_energy_equals_the_component_energy_of_eq34(run):
    # Independent routes to the strain energy of one ancestor: curvature of the linear station
    # rotations times EI/GJ summed over elements, against 1/2 q^H K_Bi q with K_s projected from
    # Exudyn's full-order stiffness. Two-node geometrically exact elements have constant
    # first-order curvature, so they differ only by the shear/axial penalty energy the density
    # leaves out (measured 1e-5 relative); 1e-3 bounds it.
    res, _ = run
    assert res.ancestors
    for a in res.ancestors:
        for g, e in a.element_energy.items():
            assert e == pytest.approx(a.block_energy[g], rel=1e-3)


def test_energy_density_scales_quadratically_and_vanishes_for_hinge_rotation(run):
    res, _ = run
    sm = res.studies[res.valley].coupled.structure
    q = np.zeros(sm.n_q)
    q[sm.index("theta12")] = 0.3  # a rigid rotation outboard of hinge 1 strains no element
    d0, _ = element_energy_density(sm, q)
    assert np.max(np.abs(d0)) <= 1e-20
    q[sm.index("B2")] = 1.0
    d1, els = element_energy_density(sm, q)
    d2, _ = element_energy_density(sm, 2.0 * q)
    assert d2 == pytest.approx(4.0 * d1, rel=1e-12)
    comp = np.array([k for k, _, _ in els])
    assert np.all(d1[comp != 1] <= 1e-20 * d1.max())  # the B2 vector strains component 2 only
    with pytest.raises(InputError, match="q: expected shape"):
        element_energy_density(sm, q[:-1])


def test_ancestor_phase_is_fixed_independently_of_the_eigenvector_gauge(run):
    res, _ = run
    a = res.ancestors[0]
    i = int(np.argmax(np.abs(a.q)))
    assert a.q[i] == pytest.approx(1.0 + 0j, abs=1e-15)
    z = 0.37 * np.exp(1.1j)  # any rescaling allowed by Eq. (22)
    assert fix_phase(z * a.q) == pytest.approx(a.q, abs=1e-14)


def test_json_holds_the_figure_numbers(run):
    res, out = run
    doc = json.loads((out / "branch_figures.json").read_text())
    assert [c["fold_deg"] for c in doc["cases"]] == list(FOLDS)
    for case, st in zip(doc["cases"], res.studies):
        assert case["flutter_speed_vstar"] == pytest.approx(st.flutter_speed_vstar, rel=1e-15)
        assert sum(case["shares"]["participation"].values()) == pytest.approx(1.0, abs=1e-12)
        ctrl = case["controlling_branch"]
        assert abs(case["root_locus"]["neutral"][ctrl]["re"]) <= 1e-8
    for name in ("fig9_root_loci.png", "fig10_vg_vf.png", "fig11_shares.png", "fig12_ancestors.png"):
        assert (out / name).stat().st_size > 10_000


def test_folds_around_switches():
    sw = [{"offset": -0.25, "fold_deg": 12.8, "from": "L", "to": "H"},
          {"offset": -0.25, "fold_deg": 9.0, "from": "H", "to": "L"},
          {"offset": -0.30, "fold_deg": 20.0, "from": "H", "to": "L"}]
    assert folds_around_switches(sw, -0.25) == pytest.approx((8.05, 10.9, 13.75), abs=1e-12)
    assert folds_around_switches(sw, -0.30) == pytest.approx((19.5, 20.5), abs=1e-12)
    with pytest.raises(InputError, match="offset -0.2 slice"):
        folds_around_switches(sw, -0.2)


def test_cli_bad_inputs(tmp_path):
    from zfold_mbs.app.cli import main

    assert main(["branches", str(CARD), "--out", str(tmp_path), "--map", str(tmp_path / "none.json")]) == 2
    bad = tmp_path / "map.json"
    bad.write_text('{"points": []}')
    assert main(["branches", str(CARD), "--out", str(tmp_path), "--map", str(bad)]) == 2
    assert main(["branches", str(CARD), "--out", str(tmp_path), "--speed-count", "1"]) == 2


def test_reproduce_stage_finds_the_map_switches():
    from zfold_mbs.studies.branch_figures import _switches

    sw = [{"offset": -0.25, "fold_deg": 9.0, "from": "H", "to": "L"}]
    assert _switches({"structure": {"0": {}}, "flutter_map": {"points": [], "switches": sw}}) is sw
    assert _switches({"structure": {"0": {}}}) is None
