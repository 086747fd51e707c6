"""`zfold reproduce` stage of the local nonlinear study: Table 5, invariants, Table 6 beside the paper's."""
from __future__ import annotations

from pathlib import Path

from zfold_mbs.nonlinear.normal_form import COEFFICIENT_NAMES
from zfold_mbs.nonlinear.study import PAPER_TABLE6, PS_OFFSET_STEP, PS_SPEED_FACTOR

__all__ = ["report_markdown", "stage_normal_form"]


def _c(z) -> str:
    return f"{z[0]:.5e} {'+' if z[1] >= 0 else '-'} {abs(z[1]):.5e}i"


def report_markdown(doc: dict, figures: list[str]) -> str:
    """Markdown of a ``normal_form.json`` document (``figures``: paths relative to the report)."""
    p = doc["point"]
    rows5 = "\n".join(f"| {k} | {_c(doc['coefficients'][k])} | {_c(doc['paper_table5'][k])} |"
                      for k in COEFFICIENT_NAMES)
    inv, pinv = doc["invariants"], doc["paper_invariants"]
    rows_inv = (f"| I1 = (2 a_LL + a_HL) / (c d) | {_c(inv['I1'])} | {_c(pinv['I1'])} |\n"
                f"| I2 = a_HH / Re a_LH | {_c(inv['I2'])} | {_c(pinv['I2'])} |\n"
                f"| I3 = abs(c)^2 / Re a_LH | {inv['I3']:.5e} | {pinv['I3']:.5e} |")
    def paper(r):  # the paper's Table 6 compares P0's normal form (unfolded at P_s)
        if (r["point"], r["normal_form"]) not in (("P0", "own"), ("Ps", "P0 unfolded")):
            return "- | -"
        e2, ei = PAPER_TABLE6[(r["point"], r["observation"])]
        return f"{e2:.5f} | {ei:.4e}"

    rows6 = "\n".join(
        f"| {r['point']} | {r['normal_form']} | {r['observation']} | {r['e2_percent']:.5f} | {r['einf_deg']:.4e} | "
        f"{paper(r)} |" for r in doc["reconstruction"])
    chk = doc["restoring_force_check"]
    sweep = doc["beta_sweep"]
    b0, b1 = sweep["0"], sweep["1.5"]
    dmax = max(abs(complex(*b1[k]) - complex(*b0[k])) / abs(complex(*b0[k])) for k in COEFFICIENT_NAMES)
    ps = doc["ps"]["point"]
    return (
        f"Point P0 (the 1:2 point of this card): offset {p['offset']:.5f}, fold {p['fold_deg']:.4f} deg, "
        f"V* {p['vstar']:.5f} (paper -0.2430, 12.65 deg, 1.943). beta = {doc['beta']:g}, omega0 = "
        f"{doc['omega0_rad_s']:.7f} rad/s, rho_work = {doc['rho_work']:.6g} (B3 tip twist "
        f"{doc['tip_twist_work_deg']:g} deg at abs(z_L) = 1; the paper's 0.0139 belongs to its unpublished "
        "eigenvector normalization).\n\n"
        "Table 5 (dimensionless, Eq. 43). The complex values depend on the eigenvector and the quadratic "
        "homological gauge; the invariants below do not (docs/normal-form.md).\n\n"
        "| coefficient | ours | paper |\n|---|---|---|\n" + rows5 + "\n\n"
        "| invariant | ours | paper Table 5 |\n|---|---|---|\n" + rows_inv + "\n\n"
        f"Restoring force (Exudyn, condensed, App. D): error against the exact condensed force at "
        f"0.25-8 x the working amplitude {', '.join(f'{e:.2e}' for e in chk['rel_errors'])}; observed order "
        f"**{chk['observed_order']:.2f}** (expected 4). Hinge beta sweep 0-1.5: c, d unchanged bit for bit, "
        f"largest relative coefficient change {dmax:.2e} (paper: 0.763 ppm at beta = 1.5; the reference "
        "kbar3 of this card is a declared choice, docs/nonlinear.md).\n\n"
        f"Table 6 (Eq. 49, {doc['record']['samples']} samples over {doc['record']['duration_s']:.2f} s). P_s = "
        f"P0 + ({PS_OFFSET_STEP:g} in offset, x{PS_SPEED_FACTOR:g} in V*) = ({ps['offset']:.5f}, "
        f"{ps['fold_deg']:.4f} deg, {ps['vstar']:.5f}), in P0's wake coordinates; at P_s both its own normal "
        "form and P0's unfolded to the P_s eigenvalues (same K^[3], same nonlinear coefficients).\n\n"
        "| point | normal form | observation | e2 [%] | e_inf [deg] | paper e2 [%] | paper e_inf [deg] |\n"
        "|---|---|---|---|---|---|---|\n" + rows6 + "\n\n"
        + "\n".join(f"![{Path(f).stem}]({f})" for f in figures) + "\n")


def stage_normal_form(card_path: Path, out_dir: Path, previous: dict):
    """Normal form, quotient and reconstruction (Sec. V B-VI A, Table 5-6, Figs. 14, 16-19)."""
    from zfold_mbs.report import StageOutput
    from zfold_mbs.card import load_card
    from zfold_mbs.io import write_json
    from zfold_mbs.nonlinear.figures import write_figures
    from zfold_mbs.nonlinear.study import normal_form_study

    sub = Path(out_dir) / "normal_form"
    study = normal_form_study(load_card(card_path), beta=0.25)
    doc = study.to_dict()
    figs = [f"normal_form/{p.name}" for p in write_figures(study, sub)]
    doc["figures"] = [Path(f).name for f in figs]
    write_json(sub / "normal_form.json", doc)
    return StageOutput(doc, report_markdown(doc, figs), tuple(figs))
