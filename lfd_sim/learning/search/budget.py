"""The search budget: how many distinct indices a lazy search may evaluate."""

from __future__ import annotations

import math

#: Size of the lazy sample that gives the reference statistics (sf, the z-scores of
#: ``ibe-z``) and the SA temperature unit.
SF_SAMPLE = 15
#: Share of the index space an optimiser may evaluate (the paper's 15 % regime).
BUDGET_SHARE = 0.15


def budget(space_size: int) -> int:
    """Distinct evaluations allowed: 15 % of the space, at least the sf sample + 10."""
    return min(space_size, max(math.ceil(BUDGET_SHARE * space_size), SF_SAMPLE + 10))
