"""Wall and CPU time of whole flutter cases: card -> flutter speed (``zfold flutter``).

Each case is what ``zfold flutter CARD [--full-order]`` does after loading the
card: linearization (structure + attachment + linear UVLM, plus the balanced
wake for the reduced study) and ``zfold_mbs.flutter.study.flutter_study``
(tracking + neutral refinement + static divergence + Eq. 33-34 shares).
Printed, best of ``--repeat`` runs, each from the card (the in-process cache of
component modes is cleared; wall time on the shared machine is noisy, the CPU
time of this process is printed beside it):

* Goland (models/goland.toml): reduced wake r_w = 8, the full-order check of
  its neutral point (``full_order_neutral``), and the full-order study (all
  2560 wake states, targeted solver with the structured wake generator);
* one Z-fold configuration (models/zfold_baseline.toml at fold 30 deg,
  baseline grid): reduced wake r_w = 4 and full order.

``--profile`` prints where the Goland full-order study spends its time.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/flutter.py [--repeat 3] [--profile]

Targets: the whole Goland case 2 s or less (SHARPy ~20 s), one Z-fold
configuration 1 s or less.
"""
import argparse
import os
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODELS = HERE.parent / "models"


def _timed(f):
    t0, c0 = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - t0, time.process_time() - c0


def _case(card, full_order, repeat):
    """Best of `repeat` runs of linearize + study; returns (study, (wall, cpu) linearize, (wall, cpu) study)."""
    from zfold_mbs.structure.basis import component_modes
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.study import flutter_study

    best = None
    for _ in range(repeat):
        component_modes.cache_clear()   # every run from the card, as one ``zfold flutter`` process
        cm, wl, cl = _timed(lambda: coupled_model(card, reduce=not full_order))
        st, ws, cs = _timed(lambda: flutter_study(card, coupled=cm, full_order=full_order))
        if best is None or wl + ws < best[1][0] + best[2][0]:
            best = (st, (wl, cl), (ws, cs))
    return best


def _line(name, wall, cpu, extra=""):
    print(f"{name:<44} wall {wall:6.2f} s  cpu {cpu:6.2f} s{extra}")


def _result(st):
    uf = "none" if st.flutter_speed is None else f"{st.flutter_speed:.4f} m/s"
    wf = "" if st.flutter_frequency is None else f", omega_f = {st.flutter_frequency:.4f} rad/s"
    return (f"  U_f = {uf}{wf}, {st.result.tracked.speeds.size} speeds, "
            f"max Eq.22 residual {st.residuals['max']:.1e}")


def _report(name, case):
    st, (wl, cl), (ws, cs) = case
    order = "full order" if st.full_order else f"r_w = {st.primitives.n_w}"
    _line(f"{name}, {order} (n_w = {st.primitives.n_w})", wl + ws, cl + cs, _result(st))
    print(f"{'':<6}linearize wall {wl:5.2f} s cpu {cl:5.2f} s, study wall {ws:5.2f} s cpu {cs:5.2f} s")
    return wl + ws, cl + cs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs per case")
    ap.add_argument("--profile", action="store_true", help="cProfile one Goland full-order study")
    args = ap.parse_args()
    t0 = time.perf_counter()
    from zfold_mbs.card import load_card
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.study import flutter_study, full_order_neutral

    print(f"imports {time.perf_counter() - t0:.2f} s; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    goland = load_card(MODELS / "goland.toml")
    red = _case(goland, False, args.repeat)
    w_red, c_red = _report("Goland", red)
    runs = [_timed(lambda: full_order_neutral(red[0])) for _ in range(args.repeat)]
    (U, w), w_fo, c_fo = min(runs, key=lambda r: r[1])
    _line("Goland, full-order neutral point from it", w_fo, c_fo, f"  U_f = {U:.4f} m/s, omega_f = {w:.4f} rad/s")
    _line("-> Goland, reduced study + full-order check", w_red + w_fo, c_red + c_fo)
    full = _case(goland, True, args.repeat)
    w_full, c_full = _report("Goland", full)
    _line("-> Goland, reduced and full-order studies", w_red + w_full, c_red + c_full)

    zfold = load_card(MODELS / "zfold_baseline.toml").with_configuration(fold_deg=30.0)
    _report("Z-fold baseline, fold 30 deg", _case(zfold, False, args.repeat))
    _report("Z-fold baseline, fold 30 deg", _case(zfold, True, args.repeat))

    if args.profile:
        import cProfile
        import pstats

        cm = coupled_model(goland, reduce=False)
        pr = cProfile.Profile()
        pr.enable()
        flutter_study(goland, coupled=cm, full_order=True)
        pr.disable()
        pstats.Stats(pr).sort_stats("cumulative").print_stats(18)


if __name__ == "__main__":
    main()
