"""`zfold reproduce` stage of the periodic-orbit study: Table 7 beside the paper's, the hinge sweep."""
from __future__ import annotations

from pathlib import Path

from zfold_mbs.nonlinear.orbits import PAPER_TABLE7

__all__ = ["report_markdown", "stage_orbits"]


def report_markdown(doc: dict, figures: list[str]) -> str:
    """Markdown of an ``orbits.json`` document (``figures``: paths relative to the report)."""
    p = doc["point"]
    high, mixed = doc["orbits"]
    ph, pm = PAPER_TABLE7["high_dominant"], PAPER_TABLE7["mixed"]
    rows = [("Period T [s]", f"{high['period_s']:.9f}", f"{ph['period_s']:.9f}", f"{mixed['period_s']:.9f}",
             f"{pm['period_s']:.8f}"),
            ("Shooting residual", f"{high['shooting_residual']:.3e}", f"{ph['shooting_residual']:.3e}",
             f"{mixed['shooting_residual']:.3e}", f"{pm['shooting_residual']:.3e}"),
            ("Relative endpoint closure", f"{high['closure']:.3e}", f"{ph['closure']:.3e}",
             f"{mixed['closure']:.3e}", f"{pm['closure']:.3e}"),
            ("Largest nontrivial abs(rho_F)", f"{high['largest_nontrivial_modulus']:.6f}",
             f"{ph['largest_nontrivial_modulus']:.6f}", f"{mixed['largest_nontrivial_modulus']:.6f}",
             f"{pm['largest_nontrivial_modulus']:.6f}"),
            ("abs(trivial multiplier - 1)", f"{high['trivial_multiplier_distance']:.1e}", "-",
             f"{mixed['trivial_multiplier_distance']:.1e}", "-"),
            ("Peak amplitudes (r_L, r_H)", "({:.3g}, {:.6f})".format(*high["peak_amplitudes"]),
             "({:.3g}, {:.6f})".format(*ph["peak_amplitudes"]), "({:.6f}, {:.6f})".format(*mixed["peak_amplitudes"]),
             "({:.6f}, {:.6f})".format(*pm["peak_amplitudes"])),
            ("Resonant-phase interval [rad]", "-", "-", f"{mixed['psi_interval_rad']:.2e}",
             f"{pm['psi_interval_rad']:g}"),
            ("26-state closure after one period", f"{high['closure_26_state']:.3e}", "-",
             f"{mixed['closure_26_state']:.3e}", "-")]
    table = "\n".join(f"| {' | '.join(r)} |" for r in rows)
    sweep = "\n".join(f"| {r['beta']:g} | {r['max_coefficient_change_ppm']:.4g} | {r['max_dr_L']:.3g} | "
                      f"{r['max_dr_H']:.3g} |" for r in doc["hinge_sweep"])
    c26 = [o["check_26_state"] for o in doc["orbits"]]
    p5 = doc["paper_table7_from_table5"]
    return (
        f"Point (the Eq. 51 analogue, docs/orbits.md): offset {p['offset']:.6f}, fold {p['fold_deg']:.5f} deg, "
        f"U {p['speed_m_s']:.4f} m/s (paper -0.2412, 12.61 deg, 4.971 m/s); unfolding (beta_L, beta_H, delta) = "
        f"({p['unfolding'][0]:.3g}, {p['unfolding'][1]:.3g}, {p['unfolding'][2]:.3g}). Period ratio "
        f"**{doc['period_ratio']:.6f}** (paper {PAPER_TABLE7['period_ratio']}).\n\n"
        "Table 7 (cubic normal form, Newton shooting and Floquet multipliers).\n\n"
        "| quantity | high dominant | paper | mixed | paper |\n|---|---|---|---|---|\n" + table + "\n\n"
        "The paper's own normal form (Table 5) at the unfolding its orbits imply (beta_L, beta_H, delta) = "
        f"({p5['unfolding'][0]:.4g}, {p5['unfolding'][1]:.4g}, {p5['unfolding'][2]:.4g}), shot by this code: largest "
        f"nontrivial moduli **{p5['largest_nontrivial_modulus'][0]:.6f}** and **{p5['largest_nontrivial_modulus'][1]:.6f}** "
        f"(paper 0.999970, 0.999852; not inputs of the inference), period ratio {p5['period_ratio']:.5f}; the "
        f"paper's periods and amplitudes are consistent with Eq. (46) to {100 * p5['delta_mismatch']:.2f} % in delta.\n\n"
        f"26-state model on each orbit for {c26[0]['n_periods']} periods: tip-twist first-harmonic amplitude "
        f"drift {c26[0]['amplitude_drift']:.2e} / {c26[1]['amplitude_drift']:.2e}, phase drift "
        f"{c26[0]['phase_drift_rad']:.2e} / {c26[1]['phase_drift_rad']:.2e} rad (high / mixed).\n\n"
        "Cubic-hinge sweep (Sec. VII; paper 0.763 ppm, 4.03e-9 and 8.82e-10 at beta = 1.5).\n\n"
        "| beta | max coefficient change [ppm] | max abs(dr_L) | max abs(dr_H) |\n|---|---|---|---|\n"
        + sweep + "\n\n"
        "Hinge channels of the critical modes (Eq. 53b beside the Eq. 34 energy shares of Fig. 11).\n\n"
        "| branch | hinge | energy share [%] | abs(d lambda / d k) [1/s per N m/rad] |\n|---|---|---|---|\n"
        + "\n".join(f"| {r['branch']} | {r['hinge']} | {100 * r['energy_share']:.3g} | "
                    f"{abs(complex(*r['dlambda_dk'])):.3g} |" for r in doc.get("hinge_channels", []))
        + "\n\n" + "\n".join(f"![{Path(f).stem}]({f})" for f in figures) + "\n")


def stage_orbits(card_path: Path, out_dir: Path, previous: dict):
    """Periodic orbits, Floquet multipliers, hinge sweep (Sec. VI B, VII, Table 7, Figs. 20-22)."""
    from zfold_mbs.report import StageOutput
    from zfold_mbs.card import load_card
    from zfold_mbs.io import write_json
    from zfold_mbs.nonlinear.orbit_figures import write_figures
    from zfold_mbs.nonlinear.orbits import wing_orbits_study

    sub = Path(out_dir) / "orbits"
    study = wing_orbits_study(load_card(card_path), beta=0.25)
    doc = study.to_dict()
    doc["time_domain_check"] = None
    figs = [f"orbits/{p.name}" for p in write_figures(study, sub)]
    doc["figures"] = [Path(f).name for f in figs]
    write_json(sub / "orbits.json", doc)
    return StageOutput(doc, report_markdown(doc, figs), tuple(figs))
