"""Shared fixtures. Tests never touch global RNG state: every draw takes a seed."""

from __future__ import annotations

import os

# First: lfd_sim pins the numerical platform before numpy loads (lfd_sim.numerics), so the
# suite's own cells run on the platform the CLI and the sweep workers run on.
import lfd_sim  # noqa: F401  isort: skip

import numpy as np
import pytest
from hypothesis import settings

os.environ.setdefault("MUJOCO_GL", "egl")

# CI runs the same hypothesis examples every time (a failure there is reproducible);
# locally, HYPOTHESIS_PROFILE=explore searches afresh.
settings.register_profile("ci", derandomize=True, deadline=None)
settings.register_profile("explore", deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

#: Nominal via-points of a pick-and-place hand path (pick, lift, carry, place), in [m].
PICK_PLACE_VIA = np.array(
    [[0.50, -0.30, 0.05], [0.45, -0.10, 0.25], [0.30, 0.15, 0.30], [0.10, 0.40, 0.15]]
)


def random_mixture(rng: np.random.Generator, k: int, d: int) -> tuple[np.ndarray, ...]:
    """A random, well-conditioned Gaussian mixture: weights (k,), means (k, d), covs (k, d, d)."""
    weights = rng.dirichlet(np.ones(k))
    means = rng.normal(0.0, 3.0, size=(k, d))
    a = rng.normal(size=(k, d, d))
    covs = a @ np.swapaxes(a, 1, 2) + 0.5 * np.eye(d)
    return weights, means, covs


@pytest.fixture(scope="session")
def trembling_demos():
    """Five synthetic trembling demonstrations (no simulator), T = 200."""
    from lfd_sim.learning import synthetic_demonstrations

    demos, _ = synthetic_demonstrations(PICK_PLACE_VIA, 5, 7)
    return demos


def narrow_k(case, k_max: int = 21):
    """``case`` with K only up to ``k_max``: for tests of how work is shared or recorded,
    not of which K wins. gmr-bic fits every K of the range at ~12.5 ms x K, ~3 s up to 21
    against ~22 s up to the default 60."""
    import dataclasses

    return dataclasses.replace(case, search=dataclasses.replace(case.search, k_max=k_max))


def narrow_case_file(
    directory, case_id: str = "case1_conveyor", k_max: int = 21, new_id: str | None = None
):
    """A copy of shipped case ``case_id`` with K only up to ``k_max``, written into
    ``directory``: :func:`narrow_k` for tests that pass a case to the CLI. Its id, and the
    file's stem, is ``new_id``, by default ``{case_id}-k{k_max}`` (a shipped id with other
    content is refused)."""
    from importlib import resources
    from pathlib import Path

    raw = resources.files("lfd_sim.cases").joinpath(f"{case_id}.toml").read_text()
    path = Path(directory) / f"{new_id or f'{case_id}-k{k_max}'}.toml"
    raw = raw.replace(f'id = "{case_id}"', f'id = "{path.stem}"', 1)
    path.write_text(f"{raw.rstrip()}\n\n[search]\nk_max = {k_max}\n")
    return path
