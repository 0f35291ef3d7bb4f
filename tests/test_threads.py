"""single_threaded() limits scikit-learn's OpenMP runtime even when scikit-learn is loaded
inside it, and costs no scikit-learn import where nothing calls it.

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
    fit_gmm(data, 3, random_state=0, backend="sklearn")  # imports scikit-learn inside
    print(json.dumps([(i["internal_api"], i["num_threads"]) for i in threadpool_info()]))
"""


def test_limit_covers_the_openmp_runtime_loaded_with_scikit_learn() -> None:
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT], check=True, capture_output=True, text=True
    ).stdout
    pools = json.loads(out.strip().splitlines()[-1])
    assert any(api == "openmp" for api, _ in pools), pools
    assert all(n == 1 for _, n in pools), pools


PUBLIC = """
import json, sys
import numpy as np
import sklearn.cluster
from threadpoolctl import threadpool_info
from lfd_sim.learning import GaussianMixtureRegressor, SearchSpace, learn_path

seen = []
def record(original):
    def wrapped(*args, **kwargs):
        pools = [i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openmp"]
        seen.append(max(pools))
        return original(*args, **kwargs)
    return wrapped

# The package's own fits run lfd_sim's K-means, which uses no OpenMP; scikit-learn's
# GaussianMixture under the estimator runs KMeans.fit, and the caller has set no limit,
# so the library must.
sklearn.cluster.KMeans.fit = record(sklearn.cluster.KMeans.fit)
t = np.linspace(0, 2 * np.pi, 130)
demos = np.stack([np.c_[t, np.sin(t) + 0.02 * k] for k in range(4)])
learn_path(demos, space=SearchSpace((0.0,), (0.0, 0.05), tuple(range(2, 6))), seed=0)
x = np.linspace(0, 1, 200)[:, None]
GaussianMixtureRegressor(n_components=3, random_state=0).fit(x, np.sin(6 * x[:, 0]))
print(json.dumps(seen))
"""


def test_the_public_fits_limit_threads_themselves() -> None:
    # Where the machine has one core, OpenMP's default team has one thread anyway.
    import os

    out = subprocess.run(
        [sys.executable, "-c", PUBLIC], check=True, capture_output=True, text=True
    ).stdout
    seen = json.loads(out.strip().splitlines()[-1])
    assert seen, "no K-means was observed: the probe does not see the fits"
    assert set(seen) == {1}, (seen, os.cpu_count())


LEAN = """
import sys
import numpy as np
from lfd_sim.learning import learn_path
t = np.linspace(0, 2 * np.pi, 130)
demos = np.stack([np.c_[t, np.sin(t) + 0.02 * k] for k in range(4)])
learn_path(demos, seed=0)
print("sklearn" in sys.modules)
"""


def test_the_default_fit_path_does_not_import_scikit_learn() -> None:
    # ~0.5 s of a fresh learn_path's ~1 s: its fits are numpy's, and need no OpenMP limit.
    out = subprocess.run(
        [sys.executable, "-c", LEAN], check=True, capture_output=True, text=True
    ).stdout
    assert out.strip().splitlines()[-1] == "False"
