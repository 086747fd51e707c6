"""Wall time of whole flutter cases: card -> flutter speed.

Prints, with the stage split (linearization = structure + attachment + linear UVLM
+ balanced wake; sweep = tracking + neutral refinement + shares):

* Goland (models/goland.toml), reduced wake r_w = 8, and its full-order neutral
  point (all 2560 wake states, sparse-plus-low-rank Newton from the reduced one);
* with ``--full-sweep`` also the full-order sweep tracked by the targeted solver
  (several minutes; where its time goes is printed by ``--profile``);
* one Z-fold configuration (models/zfold_baseline.toml at fold 30 deg, baseline grid).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/flutter.py [--full-sweep] [--profile]

Targets (issue 4): Goland 2 s or less, one Z-fold configuration 1 s or less.
"""
import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODELS = HERE.parent / "models"
# python puts this folder first on sys.path, where benchmarks/aero.py would shadow the aero package
sys.path = [p for p in sys.path if Path(p or ".").resolve() != HERE]


def _case(name, card, **kw):
    from zfold_mbs.coupled import coupled_model
    from zfold_mbs.flutter_study import flutter_study

    t0 = time.perf_counter()
    cm = coupled_model(card, reduce=not kw.get("full_order", False))
    t1 = time.perf_counter()
    st = flutter_study(card, coupled=cm, **kw)
    t2 = time.perf_counter()
    print(f"{name:<44} {t2 - t0:7.2f} s  (linearize {t1 - t0:5.2f} s, sweep {t2 - t1:6.2f} s)  "
          f"U_f = {st.flutter_speed:.4f} m/s, omega_f = {st.flutter_frequency:.4f} rad/s, "
          f"{st.result.tracked.speeds.size} speeds, max Eq.22 residual {st.residuals['max']:.1e}")
    return st, t2 - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--full-sweep", action="store_true", help="also track the Goland full-order wake (minutes)")
    ap.add_argument("--profile", action="store_true", help="cProfile the full-order sweep (with --full-sweep)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    from zfold_mbs.card import load_card
    from zfold_mbs.flutter_study import full_order_neutral

    print(f"imports {time.perf_counter() - t0:.2f} s")
    goland = load_card(MODELS / "goland.toml")
    st, t_red = _case("Goland, reduced wake r_w = 8", goland)
    t0 = time.perf_counter()
    U, w = full_order_neutral(st)
    t_fo = time.perf_counter() - t0
    print(f"{'Goland, full-order neutral point (2560 states)':<44} {t_fo:7.2f} s  U_f = {U:.4f} m/s, "
          f"omega_f = {w:.4f} rad/s  -> whole Goland case {t_red + t_fo:.2f} s")
    if args.full_sweep:
        if args.profile:
            import cProfile
            import pstats

            pr = cProfile.Profile()
            pr.enable()
        _case("Goland, full-order sweep (targeted)", goland, full_order=True)
        if args.profile:
            pr.disable()
            pstats.Stats(pr).sort_stats("cumulative").print_stats(18)
    zfold = load_card(MODELS / "zfold_baseline.toml").with_configuration(fold_deg=30.0)
    _case("Z-fold baseline, fold 30 deg, r_w = 4", zfold)


if __name__ == "__main__":
    main()
