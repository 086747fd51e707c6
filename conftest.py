"""Test-session settings shared by every package's tests (root conftest: a tests/conftest.py
would put tests/ on sys.path, where tests/zfold_mbs would shadow the package).

Each pytest-xdist worker runs one process on one of the two cores; BLAS
threads on top of that only oversubscribe the machine, so pin them to one
(set before numpy is first imported by any test module).
"""
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
