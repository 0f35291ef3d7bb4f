"""The persistent cache: a cached value equals the computed one bit for bit; corrupt and
stale entries are ignored and rewritten, never trusted."""

from __future__ import annotations

import numpy as np
from conftest import narrow_k

from lfd_sim.bench import METHODS, run_group
from lfd_sim.bench.cache import Cache
from lfd_sim.bench.gmr_search import make_evaluator
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.sim import load_case
from lfd_sim.studies.tables import ibe_table

# K up to 21: the cache's keys and round trips, on a table of 500 indices, not 1475.
CASE = narrow_k(load_case("case1_conveyor"))
METHODS_USED = [METHODS["bic"], METHODS["ibe"], METHODS["dmp"]]


def entries(cache: Cache, kind: str) -> list:
    return sorted((cache.root / kind).glob("*.npz"))


def test_a_group_from_the_cache_equals_the_group_computed(tmp_path):
    cache = Cache.at(tmp_path / "c")
    fresh = run_group(CASE, 0, METHODS_USED)
    first = run_group(CASE, 0, METHODS_USED, cache=cache)
    # The training demos and the held-out ones (their own key), and the two index spaces.
    assert len(entries(cache, "demos")) == 2 and len(entries(cache, "fits")) == 2
    heldout = cache.load_demos(CASE, 0, "heldout")
    assert heldout is not None and heldout.demos.positions.shape[0] == 2
    assert not np.array_equal(heldout.raw[0], cache.load_demos(CASE, 0).raw[0])
    again = run_group(CASE, 0, METHODS_USED, cache=cache)
    for a, b, c in zip(fresh, first, again, strict=True):
        assert a.comparable() == b.comparable() == c.comparable()
    # The entries hold every fit the group made: a second group needs none of its own.
    seeds = cell_seeds(CASE.id, 0)
    demos = cache.load_demos(CASE, 0).demos
    for result, method in zip(first[:2], (METHODS["bic"], METHODS["ibe"]), strict=True):
        evaluator = make_evaluator(CASE, method, demos, seeds)
        assert cache.load_fits(CASE, evaluator) == result.learning["n_evaluations"]


def test_the_studies_reuse_the_sweeps_fits(tmp_path):
    cache = Cache.at(tmp_path / "c")
    run_group(CASE, 0, [METHODS["ibe"]], cache=cache)
    evaluator, table = ibe_table(CASE, 0, cache=cache)
    _, plain = ibe_table(CASE, 0)
    for a, b in zip(table, plain, strict=True):
        assert a.bic == b.bic and np.array_equal(a.path_mm, b.path_mm)
        assert np.array_equal(a.gmm_covariances, b.gmm_covariances)
    # The table was stored whole: another evaluator of that configuration gets all 500.
    seeds = cell_seeds(CASE.id, 0)
    other = make_evaluator(CASE, METHODS["ibe"], evaluator.demos, seeds)
    assert cache.load_fits(CASE, other) == evaluator.space.size

    def refit(index):
        raise AssertionError(f"index {index} was fitted again")

    other._compute = refit  # a preloaded table is never fitted again, on any n_jobs
    assert len(other.evaluate_all(n_jobs=2)) == evaluator.space.size


def test_corrupt_and_stale_entries_are_ignored_and_rewritten(tmp_path):
    cache = Cache.at(tmp_path / "c")
    reference = run_group(CASE, 1, [METHODS["bic"]], cache=cache)[0]
    demo_entries = entries(cache, "demos")  # the training and the held-out demos
    (fits_entry,) = entries(cache, "fits")
    assert len(demo_entries) == 2
    for entry in demo_entries:
        entry.write_bytes(b"not a zip file")
    blob = fits_entry.read_bytes()
    fits_entry.write_bytes(blob[: len(blob) // 2])  # torn
    assert cache.load_demos(CASE, 1) is None and cache.load_demos(CASE, 1, "heldout") is None
    again = run_group(CASE, 1, [METHODS["bic"]], cache=cache)[0]
    assert again.comparable() == reference.comparable()
    assert cache.load_demos(CASE, 1) is not None  # rewritten
    assert cache.load_demos(CASE, 1, "heldout") is not None
    # Stale: an entry whose stored key is another one's (as after a version change).
    other = Cache(cache.root, (("lfd-sim", "0.0.0"),))
    assert other.load_demos(CASE, 1) is None
    for entry in demo_entries:
        np.savez(entry, key=np.array("someone else's key"))
    assert cache.load_demos(CASE, 1) is None
