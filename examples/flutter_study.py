"""Run a flutter study and plot it: the Goland wing, V-g / V-f / root-locus figures as matplotlib Figures.

In a notebook, a returned figure shows inline when it is a cell's value
(``figs["vg"]``); here they are saved next to the script's output folder.

Run:  python examples/flutter_study.py [OUT_DIR]
"""
import sys
from pathlib import Path

from zfold_mbs import api as zf


def main(out: str | None = None) -> dict:
    study = zf.flutter_study("goland")                    # reduced wake, the card's speed range
    print(f"goland: U_f = {study.flutter_speed:.2f} m/s, omega_f = {study.flutter_frequency:.2f} rad/s, "
          f"controlling branch {study.controlling_label}")
    for b in study.branches:
        if b.neutral_speed is not None:
            print(f"  {b.label:>6} ({b.ancestor}): neutral at {b.neutral_speed:.2f} m/s, {b.neutral_frequency:.2f} rad/s")
    figs = zf.flutter_figures(study)                      # {"vg", "vf", "root_locus"} -> Figure
    if out is not None:
        Path(out).mkdir(parents=True, exist_ok=True)
        for name, fig in figs.items():
            fig.savefig(Path(out) / f"goland_{name}.png", dpi=100)
    return {"study": study, "figures": figs}


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "goland_flutter")
