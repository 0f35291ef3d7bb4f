"""Seeds of one cell: one SeedSequence per (case, seed), children per purpose.

The case id enters through CRC-32 (stable across processes and machines, unlike
``hash``), so two cases with the same seed draw different demonstrations. The method does
not enter: every method of a (case, seed) learns from the same demonstrations, is
tested on the same start point and scored against the same held-out demonstrations, a
paired comparison.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

# Appended only: SeedSequence.spawn(n) gives the first children the same keys for every
# n, so a new purpose leaves every earlier stream, and every earlier result, unchanged.
PURPOSES = ("demos", "evaluator", "sample", "optimiser", "test", "heldout")


@dataclass(frozen=True)
class CellSeeds:
    """Child seed sequences of one (case, seed)."""

    demos: np.random.SeedSequence
    evaluator: np.random.SeedSequence
    sample: np.random.SeedSequence
    optimiser: np.random.SeedSequence
    test: np.random.SeedSequence
    heldout: np.random.SeedSequence


def cell_seeds(case_id: str, seed: int) -> CellSeeds:
    """The children of SeedSequence([crc32(case_id), seed]), one per purpose."""
    root = np.random.SeedSequence([zlib.crc32(case_id.encode()), int(seed)])
    return CellSeeds(*root.spawn(len(PURPOSES)))
