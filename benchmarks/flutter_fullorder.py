"""Wall and CPU time of full-order-wake flutter sweeps with the structured wake generator.

The targeted eigen path (analyses.eigen.TargetedSolver) eliminates the wake
exactly; with ``generator=CoupledModel.wake_generator`` it uses A1 = S1 + L R,
B1 = L_in R_in (analyses.structured) instead of a dense Schur form of A1.
Printed, best of ``--repeat`` runs (wall time on a shared machine is noisy; CPU
time of this process is printed beside it):

* Goland (models/goland.toml): linearization with the balanced wake (r_w = 8),
  the reduced study (``zfold_mbs.flutter.study.flutter_study``, dense
  eigen-solves) and the full-order sweep (2560 wake states, structured): the
  whole card -> flutter speed case, both orders;
* one Z-fold configuration (models/zfold_baseline.toml at fold 30 deg, baseline
  grid): linearization and full-order sweep;
* with ``--dense-reference``: the Goland full-order sweep on the dense Schur
  path (the reference, several minutes).

Full-order sweeps are ``analyses.flutter.flutter_analysis(..., method="targeted",
generator=...)`` over the card's speed grid (tracking + neutral refinement +
static divergence; no participation shares).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/flutter_fullorder.py [--repeat 3] [--dense-reference]

Targets: the whole Goland case 2 s or less (SHARPy ~20 s), one Z-fold
configuration 1 s or less.
"""
import argparse
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MODELS = HERE.parent / "models"


def _timed(f):
    t0, c0 = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - t0, time.process_time() - c0


def _best(f, repeat):
    runs = [_timed(f) for _ in range(repeat)]
    out, wall, cpu = min(runs, key=lambda r: r[1])
    return out, wall, min(r[2] for r in runs)


def _grid(card):
    import numpy as np

    f = card.flutter
    return np.linspace(f.speed_min, f.speed_max, f.speed_count)


def _line(name, wall, cpu, res=None):
    extra = ""
    if res is not None:
        uf = "none" if res.flutter_speed is None else f"{res.flutter_speed:.4f} m/s"
        wf = "" if res.flutter_frequency is None else f", omega_f = {res.flutter_frequency:.4f} rad/s"
        extra = (f"  U_f = {uf}{wf}, {res.tracked.speeds.size} speeds, "
                 f"max Eq.22 residual {res.tracked.max_residual():.1e}")
    print(f"{name:<46} wall {wall:6.2f} s  cpu {cpu:6.2f} s{extra}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs per stage")
    ap.add_argument("--dense-reference", action="store_true",
                    help="also time the Goland full-order sweep on the dense Schur path (minutes)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    from analyses.flutter import flutter_analysis
    from zfold_mbs.card import load_card
    from zfold_mbs.coupling.primitives import coupled_model
    from zfold_mbs.flutter.study import flutter_study

    print(f"imports {time.perf_counter() - t0:.2f} s")

    goland = load_card(MODELS / "goland.toml")
    grid = _grid(goland)
    cm, w_lin, c_lin = _best(lambda: coupled_model(goland), args.repeat)
    _line(f"Goland linearize (n_w = {cm.full.n_w}, r_w = {cm.reduced.n_w})", w_lin, c_lin)
    red, w_red, c_red = _best(lambda: flutter_study(goland, coupled=cm), args.repeat)
    _line("Goland reduced study (flutter_study)", w_red, c_red, red.result)

    def full_sweep():
        # the generator's setup (doubling powers, moments) is part of the timed sweep
        cm.__dict__.pop("wake_generator", None)
        return flutter_analysis(cm.full, grid, method="targeted", generator=cm.wake_generator)

    full, w_full, c_full = _best(full_sweep, args.repeat)
    _line("Goland full-order sweep (structured)", w_full, c_full, full)
    _line("-> whole Goland case, reduced + full order", w_lin + w_red + w_full, c_lin + c_red + c_full)
    if args.dense_reference:
        ref, w_ref, c_ref = _timed(lambda: flutter_analysis(cm.full, grid, method="targeted"))
        _line("Goland full-order sweep (dense Schur form)", w_ref, c_ref, ref)

    zfold = load_card(MODELS / "zfold_baseline.toml").with_configuration(fold_deg=30.0)
    zgrid = _grid(zfold)
    zm, w_zl, c_zl = _best(lambda: coupled_model(zfold, reduce=False), args.repeat)
    _line(f"Z-fold 30 deg linearize (n_w = {zm.full.n_w})", w_zl, c_zl)

    def z_sweep():
        zm.__dict__.pop("wake_generator", None)
        return flutter_analysis(zm.full, zgrid, method="targeted", generator=zm.wake_generator)

    zres, w_zs, c_zs = _best(z_sweep, args.repeat)
    _line("Z-fold 30 deg full-order sweep (structured)", w_zs, c_zs, zres)
    _line("-> one Z-fold configuration, full order", w_zl + w_zs, c_zl + c_zs)


if __name__ == "__main__":
    main()
