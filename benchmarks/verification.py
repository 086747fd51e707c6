"""Wall time of `zfold verify` (paper Sec. III) on the baseline card: quick subset and full design.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/verification.py [--quick-only]

Prints the spatial, ROM and total times and the number of models analysed.
"""
from __future__ import annotations

import sys
from pathlib import Path


from zfold_mbs.card import load_card  # noqa: E402
from zfold_mbs.studies.verification import VerificationPlan, run_verification  # noqa: E402

CARD = Path(__file__).resolve().parents[1] / "models" / "zfold_baseline.toml"


def main() -> None:
    card = load_card(CARD)
    plans = [("quick", VerificationPlan.quick())]
    if "--quick-only" not in sys.argv:
        plans.append(("paper", VerificationPlan.paper()))
    for name, plan in plans:
        ver = run_verification(card, plan)
        t = ver.timings_s
        print(f"{name:6s}: {plan.n_models():3d} models, spatial {t['spatial']:6.1f} s, ROM {t['rom']:6.1f} s, "
              f"total {t['total']:6.1f} s (V_f* ref {ver.reference.vstar:.5f})")


if __name__ == "__main__":
    main()
