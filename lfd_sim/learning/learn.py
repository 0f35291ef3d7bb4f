"""The paper's method on anyone's demonstrations, in one call: :func:`learn_path`.

Demonstrations come in the user's own length unit with D = 2 or 3 position columns; the
method scatters them with noise, fits GMMs over (t, positions) by K-means + EM, reproduces
a path by GMR and picks (mu_noise, sigma_noise, K) by a criterion with an optimiser. With
a scale-invariant criterion (``ibe-z``, ``bic``, ``eudis``) the contract is equivariance:
demonstrations and noise grid scaled by s give the same index and s times the path.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lfd_sim.errors import DemonstrationError, InvalidInputError
from lfd_sim.learning.checks import as_finite_array
from lfd_sim.learning.data.demos import recording_times
from lfd_sim.learning.search.budget import SF_SAMPLE, budget
from lfd_sim.learning.search.criteria import get_criterion
from lfd_sim.learning.search.evaluator import IndexEvaluator, make_objective
from lfd_sim.learning.search.optimisers import make_optimiser
from lfd_sim.learning.search.space import SearchSpace
from lfd_sim.learning.threads import single_threaded

#: Default noise grid, as fractions of the demonstrations' spread (see default_space).
MU_FRACTIONS = (-0.1, -0.05, 0.0, 0.05, 0.1)
SIGMA_FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4)


def k_grid(top: int) -> tuple[int, ...]:
    """The default grid's rule up to ``top``: every K from 2 to 20, then steps of one ratio,
    5 ** (1 / 12) ~ 1.14, rounded (23, 26, ...); :data:`K_GRID` is ``k_grid(171)``."""
    steps = []
    i = 1
    while (k := round(20 * 5 ** (i / 12))) <= top:
        steps.append(k)
        i += 1
    return tuple(range(2, min(20, top) + 1)) + tuple(steps)


#: Default K grid (capped by the number of fitted points): every K from 2 to 20, then 16
#: steps of one ratio, 5 ** (1 / 12) ~ 1.14, to 171 (23, 26, ..., 100, 114, 131, 150, 171).
#: Why it reaches 171: on LASA's 26 shapes a noise-free fit of every K from 2 to 100 puts
#: the least BIC at K 52-81 and the least Eudis at 13-93, and the protocol's own AIC search
#: (noise grid, SA-RL, all 260 fits) on this rule continued to 256 chose at most K = 171
#: (median 114), so a grid that stops at 21 or 100 binds the criteria (the report's rule:
#: at most 10 % of a method's fits at the upper bound). Why relative steps past 20: the
#: criteria's curves are flat there and a fit's cost grows with K; the grid's summed K is
#: 1,411, 6.1x that of 2-21 (230), where every K to 171 would be 14,705 (64x).
K_GRID: tuple[int, ...] = k_grid(171)
#: The default grid's least and greatest K.
K_RANGE = (K_GRID[0], K_GRID[-1])


@dataclass(frozen=True, eq=False)
class LearnedPath:
    """A path learned from demonstrations, and how it was chosen.

    Attributes:
        path: Reproduced path, shape (T, D), in the demonstrations' unit.
        n_components: K chosen.
        mu_noise: Noise mean chosen, in the demonstrations' unit.
        sigma_noise: Noise standard deviation chosen, in the demonstrations' unit.
        criterion: Criterion name.
        criterion_value: Its value at the chosen index (lower is better).
        evaluations: Distinct indices fitted by the search (reference sample included).
        space_size: Indices in the grid.
        index: Chosen (i_mu, i_sigma, i_k).
        bic: BIC of the chosen fit (data in the demonstrations' unit, t in steps).
        eudis: Eudis of the chosen path, in the demonstrations' unit.
        optimiser: Optimiser name.
        seed: The seed given.
        weights: GMM weights, shape (K,).
        means: GMM means over (t [steps], positions), shape (K, 1 + D).
        covariances: GMM covariances, shape (K, 1 + D, 1 + D).
    """

    path: np.ndarray = field(repr=False)
    n_components: int
    mu_noise: float
    sigma_noise: float
    criterion: str
    criterion_value: float
    evaluations: int
    space_size: int
    index: tuple[int, int, int]
    bic: float
    eudis: float
    optimiser: str
    seed: int
    weights: np.ndarray = field(repr=False)
    means: np.ndarray = field(repr=False)
    covariances: np.ndarray = field(repr=False)

    @property
    def gmm(self) -> dict[str, np.ndarray]:
        """The chosen GMM: ``weights`` (K,), ``means`` (K, 1+D), ``covariances``."""
        return {"weights": self.weights, "means": self.means, "covariances": self.covariances}

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly: every field, arrays as nested lists."""
        return {
            "path": self.path.tolist(),
            "n_components": self.n_components,
            "mu_noise": self.mu_noise,
            "sigma_noise": self.sigma_noise,
            "criterion": self.criterion,
            "criterion_value": self.criterion_value,
            "evaluations": self.evaluations,
            "space_size": self.space_size,
            "index": list(self.index),
            "bic": self.bic,
            "eudis": self.eudis,
            "optimiser": self.optimiser,
            "seed": self.seed,
            "gmm": {k: v.tolist() for k, v in self.gmm.items()},
        }


def as_demo_array(
    demos: np.ndarray | Sequence[np.ndarray],
    times: Sequence[np.ndarray] | None = None,
    n_points: int | None = None,
) -> np.ndarray:
    """Demonstrations as one array (n, T, D), resampling recordings of different lengths.

    Args:
        demos: An array (n, T, D), or a list of n arrays (T_i, D).
        times: Optional timestamps per recording, (T_i,), strictly increasing (any unit).
            Without, each recording is taken as evenly sampled.
        n_points: Common T after resampling (default: the longest recording's T_i).

    Returns:
        Shape (n, T, D), linearly interpolated at T instants evenly spread over each
        recording's own duration (the method's time input is the step index).

    Raises:
        DemonstrationError: fewer than 2 demonstrations, D not 2 or 3, fewer than 2
            points, non-finite values, bad timestamps.
    """
    if isinstance(demos, np.ndarray) and times is None and n_points is None:
        array = as_finite_array(demos, "demos", ndim=3, error=DemonstrationError)
        recordings = list(array)
    else:
        recordings = [
            as_finite_array(r, f"demos[{i}]", ndim=2, error=DemonstrationError)
            for i, r in enumerate(demos)
        ]
    if len(recordings) < 2:
        raise DemonstrationError(
            f"at least 2 demonstrations are needed to learn a path, got {len(recordings)}"
        )
    dims = {r.shape[1] for r in recordings}
    if len(dims) != 1 or not dims <= {2, 3}:
        raise DemonstrationError(
            f"every demonstration needs D = 2 or 3 position columns (the same D), got "
            f"{sorted(dims)}"
        )
    if min(r.shape[0] for r in recordings) < 2:
        raise DemonstrationError("each demonstration needs at least 2 points")
    if times is not None and len(times) != len(recordings):
        raise DemonstrationError(f"got {len(times)} timestamp arrays for {len(recordings)} demos")
    t_len = int(n_points or max(r.shape[0] for r in recordings))
    if t_len < 2:
        raise DemonstrationError(f"n_points (T) must be at least 2, got {t_len}")
    out = []
    for i, r in enumerate(recordings):
        stamps = recording_times(times, i, r.shape[0])
        if r.shape[0] == t_len and times is None:
            out.append(r)  # already on the common grid: no interpolation rounding
            continue
        query = np.linspace(stamps[0], stamps[-1], t_len)
        out.append(np.stack([np.interp(query, stamps, r[:, a]) for a in range(r.shape[1])], 1))
    return np.stack(out)


def spread(demos: np.ndarray) -> float:
    """The demonstrations' spread: the median over time of the RMS distance of the
    demonstrations from their mean, in their unit. Shape (n, T, D) -> scalar."""
    dev = demos - demos.mean(axis=0, keepdims=True)
    return float(np.median(np.sqrt((dev**2).sum(axis=2).mean(axis=0))))


def default_space(demos: np.ndarray) -> SearchSpace:
    """The grid :func:`learn_path` searches when none is given.

    With s = :func:`spread` (the demonstrations' own variation): mu_noise in
    {-0.1, -0.05, 0, 0.05, 0.1} * s, sigma_noise in {0, 0.1, 0.2, 0.3, 0.4} * s, and K
    on :data:`K_GRID` (2-20, then ~14 % steps to 171; at most the number of points).
    Because it scales with the demos, the grid is in their unit and the search is
    equivariant. Identical demonstrations (s = 0) get no noise.
    """
    s = spread(demos)
    n, t_len, _ = demos.shape
    k_max = max(K_GRID[0], n * t_len)
    ks = tuple(k for k in K_GRID if k <= k_max)
    if not (s > 0 and math.isfinite(s)):
        return SearchSpace((0.0,), (0.0,), ks)
    return SearchSpace(
        tuple(f * s for f in MU_FRACTIONS), tuple(f * s for f in SIGMA_FRACTIONS), ks
    )


def learn_path(
    demos: np.ndarray | Sequence[np.ndarray],
    *,
    criterion: str = "ibe-z",
    optimiser: str = "sa-rl",
    space: SearchSpace | None = None,
    seed: int = 0,
    times: Sequence[np.ndarray] | None = None,
    n_points: int | None = None,
    max_evaluations: int | None = None,
) -> LearnedPath:
    """Learn a path from demonstrations with the paper's method (noise + GMM/GMR + search).

    Args:
        demos: Array (n, T, D) with D = 2 or 3, or a list of (T_i, D) arrays (resampled
            to a common T, see :func:`as_demo_array`), in your own length unit.
        criterion: A registered criterion (``"ibe-z"``, ``"bic"``, ``"eudis"``,
            ``"lnk-bic"``, ``"ibe"``, yours) or a ``module:attr`` path.
        optimiser: ``"sa-rl"`` (the paper's), ``"sa"``, ``"exhaustive"``, ... The
            exhaustive search takes its statistics over the whole table; the others take
            them from a random sample of 15 indices charged to a budget of 15 % of the
            grid (at least 25), as the benchmark does.
        space: mu_noise and sigma_noise in your unit, and the K range (default:
            :func:`default_space`).
        seed: Fixes every draw (noise, K-means, sample, optimiser).
        times: Optional timestamps of list recordings.
        n_points: Common T of list recordings.
        max_evaluations: Budget override (distinct indices).

    Returns:
        The chosen path and its index.

    Raises:
        DemonstrationError, SearchSpaceError, InvalidInputError: bad input.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InvalidInputError(f"seed must be an integer >= 0, got {seed!r}")
    array = as_demo_array(demos, times, n_points)
    grid = default_space(array) if space is None else space
    if not isinstance(grid, SearchSpace):
        raise InvalidInputError(f"space must be a SearchSpace, got {type(grid).__name__}")
    spec = get_criterion(criterion)
    fit_seed, sample_seed, search_seed = np.random.SeedSequence(int(seed)).spawn(3)
    evaluator = IndexEvaluator(array, grid, seed=fit_seed)
    eager = optimiser == "exhaustive"
    limit = grid.size if eager else (max_evaluations or budget(grid.size))
    objective = make_objective(
        evaluator,
        spec,
        mode="eager" if eager else "lazy",
        rng=np.random.default_rng(sample_seed),
        sf_sample=min(SF_SAMPLE, grid.size),
        max_evaluations=None if eager else limit,
    )
    # One native thread for the search's small fits, whatever the caller's limits: on two
    # cores scikit-learn's K-means otherwise spins an OpenMP team per call and each fit
    # takes ~100x longer (learning/threads.py).
    with single_threaded():
        result = make_optimiser(optimiser).minimise(
            objective, rng=np.random.default_rng(search_seed)
        )
        chosen = evaluator.evaluate(result.best_index)
    return LearnedPath(
        path=chosen.path_mm,
        n_components=chosen.n_components,
        mu_noise=chosen.mu_noise,
        sigma_noise=chosen.sigma_noise,
        criterion=spec.name,
        criterion_value=float(result.best_value),
        evaluations=objective.n_evaluations,
        space_size=grid.size,
        index=tuple(int(i) for i in result.best_index),  # type: ignore[arg-type]
        bic=chosen.bic,
        eudis=chosen.eudis,
        optimiser=optimiser,
        seed=int(seed),
        weights=chosen.gmm_weights,  # type: ignore[arg-type]
        means=chosen.gmm_means,  # type: ignore[arg-type]
        covariances=chosen.gmm_covariances,  # type: ignore[arg-type]
    )
