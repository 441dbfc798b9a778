"""The dense-LU unit of the tabulation figure (docs/performance.md): a 1000 x 1000 LU on one
thread, median of 9, as wall and process CPU seconds on one line ("wall cpu"). Run with
OPENBLAS_NUM_THREADS=1 and /usr/bin/python3; SciPy's lu_factor if present, else NumPy's
solve (also one getrf, plus a negligible substitution)."""

import statistics
import time

import numpy as np

try:
    from scipy.linalg import lu_factor as factor
except ImportError:
    def factor(a):
        return np.linalg.solve(a, np.ones(a.shape[0]))

a = np.random.default_rng(0).standard_normal((1000, 1000))
factor(a)  # warm up
wall, cpu = [], []
for _ in range(9):
    w, c = time.perf_counter(), time.process_time()
    factor(a)
    wall.append(time.perf_counter() - w)
    cpu.append(time.process_time() - c)
print(f"{statistics.median(wall):.5f} {statistics.median(cpu):.5f}")
