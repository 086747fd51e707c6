"""Dense vs targeted (structural Schur complement) eigen paths on a large synthetic wake.

Prints wall times of one dense Eq. (22) solve, the one-off Schur form of A1,
one targeted solve of all structural branches, and a whole speed sweep with
each path, plus the largest eigenvalue difference between the paths.

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /work/venv/bin/python benchmarks/eigen_paths.py [n_w]
"""
import sys
import time

import numpy as np

sys.path.insert(0, "tests/analyses")
from _descriptor_models import random_primitives  # noqa: E402

from analyses.descriptor import assemble  # noqa: E402
from analyses.eigen import TargetedSolver, eig_dense  # noqa: E402
from analyses.participation import participation, state_groups  # noqa: E402
from analyses.tracking import track_branches  # noqa: E402


def main(n_w: int = 1500) -> None:
    p = random_primitives(1, n_q=11, m=64, n_w=n_w)
    U = 1.5
    pen = assemble(p, U)
    t0 = time.perf_counter()
    d = eig_dense(pen.E, pen.L, select=lambda lam: lam.imag > 0.3)
    t_dense = time.perf_counter() - t0
    # the structural branches: left-right participation (Eq. 33) of q, v at least one half
    groups = state_groups(pen.blocks, {"structure": np.arange(p.n_q)})
    keep = [j for j in range(len(d))
            if participation(pen.E, d.right[:, j], d.left[:, j], groups).shares[0] >= 0.5]
    d = d.take(keep)
    t0 = time.perf_counter()
    ts = TargetedSolver(p)
    t_schur = time.perf_counter() - t0
    t0 = time.perf_counter()
    t = ts.solve(U, d.eigenvalues * (1 + 1e-3j))
    t_target = time.perf_counter() - t0
    diff = np.max(np.abs(t.eigenvalues - d.eigenvalues))
    print(f"n_w={n_w}  n={pen.E.shape[0]}  pairs={len(d)}")
    print(f"dense eig (one speed)          {t_dense:8.3f} s")
    print(f"Schur form of A1 (once)        {t_schur:8.3f} s")
    print(f"targeted solve (one speed)     {t_target:8.3f} s   max|dlam| = {diff:.2e}")
    grid = np.linspace(0.05, 4.0, 12)
    t0 = time.perf_counter()
    tr = track_branches(p, grid, method="targeted", solver=ts)
    t_sweep = time.perf_counter() - t0
    print(f"targeted sweep, {tr.speeds.size} speeds     {t_sweep:8.3f} s   "
          f"max Eq.22 residual {tr.max_residual():.1e}  (Schur form reused)")
    print(f"dense sweep estimate           {t_dense * tr.speeds.size:8.3f} s   "
          f"({tr.speeds.size} x one dense solve)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1500)
