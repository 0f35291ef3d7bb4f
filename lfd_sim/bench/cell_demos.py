"""What a cell starts from: its compiled scene, the test episode's object start, and the
demonstrations of (case, seed) (recorded, or from the cache, or the user's own) with their
held-out set.

Every method of a (case, seed) reads the same ones: the common random numbers that the
paired comparisons rest on.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from lfd_sim.bench.heldout import HELDOUT_DEMOS
from lfd_sim.bench.seeds import cell_seeds
from lfd_sim.bench.user_demos import read_user_demos
from lfd_sim.sim import Demonstrations, build_cell, generate_demonstrations
from lfd_sim.sim.scene import Cell
from lfd_sim.task.spec import CaseSpec

if TYPE_CHECKING:
    from lfd_sim.bench.cache import Cache


@lru_cache(maxsize=8)
def cached_cell(case: CaseSpec) -> Cell:
    """Compiling a cell takes ~0.1 s; a worker reuses it across its cells."""
    return build_cell(case)


def episode_start_xy(case: CaseSpec, rng: np.random.Generator) -> np.ndarray:
    """Object start (x, y) [m] of the test episode: demos' pick point + offset + jitter."""
    nominal = np.asarray(case.demos.via[0][:2]) + np.asarray(case.test.start_offset)
    return nominal + rng.uniform(-case.test.start_jitter_m, case.test.start_jitter_m, size=2)


def record_demos(case: CaseSpec, seed: int, cache: Cache | None = None) -> Demonstrations:
    """The demonstrations of (case, seed): from the cache, or recorded (and stored).

    Raises:
        SimulationError: they cannot be recorded (see ``generate_demonstrations``).
    """
    if case.user_demos:  # the user's own demonstrations (--demos), for every seed
        return read_user_demos(case.user_demos, case)
    recorded = cache.load_demos(case, seed) if cache is not None else None
    if recorded is None:
        seeds = cell_seeds(case.seed_id, seed)
        recorded = generate_demonstrations(cached_cell(case), np.random.default_rng(seeds.demos))
        if cache is not None:
            cache.save_demos(case, seed, recorded)
    return recorded


def record_heldout(case: CaseSpec, seed: int, cache: Cache | None = None) -> Demonstrations | None:
    """The held-out demonstrations of (case, seed) (:mod:`lfd_sim.bench.heldout`), from
    the cache or recorded from their own seed stream; None for a user's own demonstrations
    (nothing is held out of them).

    Raises:
        SimulationError: they cannot be recorded.
    """
    if case.user_demos:
        return None
    recorded = cache.load_demos(case, seed, "heldout") if cache is not None else None
    if recorded is None:
        seeds = cell_seeds(case.seed_id, seed)
        recorded = generate_demonstrations(
            cached_cell(case), np.random.default_rng(seeds.heldout), n_demos=HELDOUT_DEMOS
        )
        if cache is not None:
            cache.save_demos(case, seed, recorded, "heldout")
    return recorded
