#!/usr/bin/env python3
"""The QD core on its own: CMA-MAE on the 20-D LP sphere with a passive result archive, as
examples/lp_sphere_cma_mae.cpp does in C++ (docs/qd-core.md, qd-reference 1.2).

    PYTHONPATH=build/release/python python3 examples/python/lp_sphere.py [iterations]
"""
import sys

import numpy as np

from qdgrasp import qd

iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
n = 20
sphere = qd.LinearProjection(n, "sphere")
b = sphere.measure_bound
# CMA-MAE: the archive's threshold learns slowly (learning_rate < 1, threshold_min finite).
archive = qd.GridArchive([50, 50], [-b, -b], [b, b], solution_dim=n, learning_rate=0.01, threshold_min=0.0)
result = qd.GridArchive([50, 50], [-b, -b], [b, b], solution_dim=n)
scheduler = qd.cma_mae(archive, np.zeros(n), emitters=3, sigma0=0.5, batch_size=36, seed=42, result_archive=result)
for it in range(1, iterations + 1):
    solutions = scheduler.ask()                     # (108, 20): 3 emitters x 36
    objectives, descriptors = sphere.evaluate(solutions)
    scheduler.tell(objectives, descriptors)
    if it % max(1, iterations // 10) == 0:
        r = scheduler.result_archive
        print(f"iteration {it:5d}  evaluations {it * scheduler.batch_size:7d}  coverage {100 * r.coverage:5.1f}%  "
              f"QD {r.normalized_qd_score:.2f}")
best = scheduler.result_archive.best
print(f"best objective {best['objective']:.3f} after {iterations * scheduler.batch_size} evaluations")
