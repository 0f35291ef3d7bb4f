"""single_threaded() limits scikit-learn's OpenMP runtime even before scikit-learn is loaded.

threadpoolctl only limits libraries loaded when the limit is entered. The fits import
scikit-learn lazily, so a plain ``threadpool_limits(1)`` entered first left K-means on one
OpenMP thread per core, and two worker processes then ran it ~100x slower.
"""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = """
import json, sys
from threadpoolctl import threadpool_info
from lfd_sim.learning import single_threaded
assert "sklearn" not in sys.modules, "the test needs a process without scikit-learn"
with single_threaded():
    import numpy as np
    from lfd_sim.learning.mixture.gmm import fit_gmm
    data = np.random.default_rng(0).normal(size=(200, 4))
    fit_gmm(data, 3, random_state=0)  # imports scikit-learn inside the limit
    print(json.dumps([(i["internal_api"], i["num_threads"]) for i in threadpool_info()]))
"""


def test_limit_covers_the_openmp_runtime_loaded_with_scikit_learn() -> None:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], check=True, capture_output=True, text=True
    ).stdout
    pools = json.loads(out.strip().splitlines()[-1])
    assert any(api == "openmp" for api, _ in pools), pools
    assert all(n == 1 for _, n in pools), pools
