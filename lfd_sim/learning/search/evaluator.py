"""Deterministic, memoised evaluation of search indices, and the objective optimisers see.

Evaluating an index (mu_noise, sigma_noise, K) means: scatter the demonstrations with
noise, fit a GMM on (t, x, y, z) by K-means + EM, reproduce the path by GMR at
t = 0..T-1, and compute BIC and Eudis (against the noise-free demonstrations).

Determinism: the noise draw derives from (run seed, i_mu, i_sigma) and the K-means seed
from (run seed, i_mu, i_sigma, i_k), never from the order of evaluation. So an index has
one value, the exhaustive table is the ground truth, and every K at one noise level is
fitted on the same noisy data (BIC compares models of the same data, as it must).

Without noise (sigma_noise = 0, no original points kept besides the copies) the data of
every mu_noise is the noise-free data shifted by mu_noise on the noised axes. The fit
commutes with that shift (:mod:`lfd_sim.learning.mixture.gmm`: it runs on standardised
columns), so those indices share one fit per K, of the noise-free data with a K-means
seed from (run seed, K), shifted by mu_noise: the same model, fitted once instead of once
per mu_noise. Evaluators of one demonstration set and configuration can share these fits
(``noise_free_fits``), e.g. a noise-free method's and a noise-grid method's.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from lfd_sim.errors import BudgetExhausted, InvalidInputError
from lfd_sim.learning.checks import as_finite_array, as_rng, as_seed_sequence
from lfd_sim.learning.data.demos import DemonstrationSet, stack_time_position
from lfd_sim.learning.data.noise import NoiseStrategy
from lfd_sim.learning.mixture.gmm import (
    DEFAULT_REG_COVAR,
    FittedGMM,
    check_n_components,
    fit_gmm,
)
from lfd_sim.learning.mixture.gmr import gmr
from lfd_sim.learning.search.criteria import Criterion, TableStats, eudis, get_criterion
from lfd_sim.learning.search.space import Index, SearchSpace
from lfd_sim.learning.threads import single_threaded

#: A path in [mm], shape (T, 3) -> its minimum clearance to obstacles, in [m].
ClearanceFn = Callable[[np.ndarray], float]


@dataclass(frozen=True, eq=False)
class IndexEvaluation:
    """What evaluating one index produced.

    Attributes:
        index: (i_mu, i_sigma, i_k).
        mu_noise: In [mm].
        sigma_noise: In [mm].
        n_components: K.
        bic: BIC of the noisy data (eq. 20), positions in [mm], t in steps.
        eudis: Eudis of the reproduced path (eq. 21), in [mm].
        log_likelihood: Total ln L of the fitted data.
        converged: Whether EM met its tolerance.
        path_mm: Reproduced path, shape (T, 3), in [mm].
        clearance: Minimum clearance of the path to obstacles, in [m], if a clearance
            function was given.
        gmm_weights: Fitted weights, shape (K,).
        gmm_means: Fitted means over (t [steps], x, y, z [mm]), shape (K, 4).
        gmm_covariances: Fitted covariances, shape (K, 4, 4).
    """

    index: Index
    mu_noise: float
    sigma_noise: float
    n_components: int
    bic: float
    eudis: float
    log_likelihood: float
    converged: bool
    path_mm: np.ndarray = field(repr=False)
    clearance: float | None = None
    gmm_weights: np.ndarray | None = field(default=None, repr=False)
    gmm_means: np.ndarray | None = field(default=None, repr=False)
    gmm_covariances: np.ndarray | None = field(default=None, repr=False)


def _child_seed(root: np.random.SeedSequence, *key: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, *key))


def _kmeans_seed(seq: np.random.SeedSequence) -> int:
    """A K-means seed (a legacy RandomState's int) from a seed sequence."""
    return int(seq.generate_state(1)[0] % (2**31 - 1))


class IndexEvaluator:
    """Evaluates indices of a :class:`SearchSpace` on one demonstration set, memoised.

    Args:
        demos: The noise-free demonstrations: a :class:`DemonstrationSet` (learned in
            [mm], the unit of the shipped cases' grids), or an array (n, T, D) of D >= 1
            position columns in the user's own unit (then ``space``'s noise values and
            every length below are in that unit too).
        space: The index grid.
        seed: Run seed (int or SeedSequence); with the index it fixes every draw.
        noise: How noise enriches the data.
        reg_covar: GMM covariance floor, relative to each column's variance (:mod:`.gmm`).
        max_iter: EM iterations at most.
        tol: EM tolerance.
        clearance: Optional picklable callable path[mm] -> clearance [m].
        noise_free_fits: A store of the noise-free fits per K to share with other
            evaluators of the same demonstrations, seed, noise copies and EM settings
            (module docstring); by default the evaluator keeps its own.
    """

    def __init__(
        self,
        demos: DemonstrationSet | np.ndarray,
        space: SearchSpace,
        *,
        seed: int | np.random.SeedSequence,
        noise: NoiseStrategy | None = None,
        reg_covar: float = DEFAULT_REG_COVAR,
        max_iter: int = 200,
        tol: float = 1e-3,
        clearance: ClearanceFn | None = None,
        noise_free_fits: dict[int, FittedGMM] | None = None,
    ) -> None:
        self.demos = demos
        self.space = space
        self.root_seed = as_seed_sequence(seed)
        self.noise = noise or NoiseStrategy()
        self.reg_covar = float(reg_covar)
        self.max_iter = int(max_iter)
        self.tol = float(tol)
        self.clearance = clearance
        self._cache: dict[int, IndexEvaluation] = {}
        # Fits without clearance, shared by the evaluators made by with_clearance().
        self._fits: dict[int, IndexEvaluation] = {}
        # Noise-free fits per K (module docstring), possibly shared with other evaluators.
        self._noise_free: dict[int, FittedGMM] = {} if noise_free_fits is None else noise_free_fits
        if isinstance(demos, DemonstrationSet):
            positions = demos.positions_mm
        else:
            positions = as_finite_array(demos, "demos", ndim=3)
            if positions.shape[0] < 2 or positions.shape[1] < 2 or positions.shape[2] < 1:
                raise InvalidInputError(
                    "demos must have shape (n >= 2, T >= 2, D >= 1), got "
                    f"{positions.shape}; give at least two demonstrations of two points"
                )
        n_demos, t_len, _ = positions.shape
        check_n_components(max(space.n_components), self.noise.n_fitted_demos(n_demos) * t_len)
        self._demos_mm = positions
        self._t = np.arange(t_len, dtype=np.float64)

    @property
    def n_computed(self) -> int:
        """How many distinct indices have been fitted so far."""
        return len(self._cache)

    def with_clearance(self, clearance: ClearanceFn | None) -> IndexEvaluator:
        """An evaluator of the same fits with another clearance function.

        Both evaluators share their fits (each index is fitted once for the two): only
        the clearance differs, and it is a function of the reproduced path alone. Used
        to evaluate the constrained and the unconstrained criterion on one table.
        """
        # Not copy.copy: that goes through __getstate__, which drops the fits.
        other = object.__new__(IndexEvaluator)
        other.__dict__.update(self.__dict__, clearance=clearance, _cache={})
        return other  # other._fits is self._fits

    def fits(self) -> list[IndexEvaluation]:
        """Every fit made so far (or preloaded), without clearance, in flat order."""
        return [self._fits[f] for f in sorted(self._fits)]

    def preload(self, fits: Iterable[IndexEvaluation]) -> None:
        """Take fits made earlier by an evaluator of the same configuration (a cache).

        They must come from the same demonstrations, grid, noise strategy, EM settings
        and seed: then they equal what this evaluator would compute, bit for bit.
        """
        for fit in fits:
            self._fits.setdefault(self.space.flat(fit.index), replace(fit, clearance=None))

    def cached(self, index: Index) -> IndexEvaluation | None:
        """The evaluation of ``index`` if already computed."""
        return self._cache.get(self.space.flat(index))

    def evaluate(self, index: Index) -> IndexEvaluation:
        """Evaluate one index (memoised)."""
        flat = self.space.flat(index)
        hit = self._cache.get(flat)
        if hit is None:
            fit = self._fits.get(flat)
            if fit is None:
                fit = self._compute(tuple(int(i) for i in index))  # type: ignore[arg-type]
                self._fits[flat] = fit
            hit = self._with_clearance(fit)
            self._cache[flat] = hit
        return hit

    def _with_clearance(self, fit: IndexEvaluation) -> IndexEvaluation:
        if self.clearance is None:
            return fit
        return replace(fit, clearance=float(self.clearance(fit.path_mm)))

    def evaluate_many(self, indices: Iterable[Index], n_jobs: int = 1) -> list[IndexEvaluation]:
        """Evaluate several indices, in worker processes when ``n_jobs > 1``.

        Workers run with one BLAS/OpenMP thread each: small GMM fits are slower, not
        faster, with more threads. Results do not depend on ``n_jobs``.
        """
        indices = [(int(idx[0]), int(idx[1]), int(idx[2])) for idx in indices]
        # Only what has no fit yet goes to the workers: fits preloaded from a cache or
        # shared with another evaluator are not recomputed.
        missing = [idx for idx in dict.fromkeys(indices) if self.space.flat(idx) not in self._fits]
        n_jobs = max(1, min(int(n_jobs), len(missing), os.cpu_count() or 1))
        if n_jobs == 1:
            with single_threaded():
                for idx in missing:
                    self.evaluate(idx)
        elif missing:
            chunks = [missing[i::n_jobs] for i in range(n_jobs)]
            with ProcessPoolExecutor(max_workers=n_jobs) as pool:
                for evaluations in pool.map(_evaluate_chunk, [self] * n_jobs, chunks):
                    for ev in evaluations:
                        flat = self.space.flat(ev.index)
                        self._fits.setdefault(flat, replace(ev, clearance=None))
                        self._cache[flat] = ev
        return [self.evaluate(idx) for idx in indices]

    def evaluate_all(self, n_jobs: int = 1) -> list[IndexEvaluation]:
        """The exhaustive table, in flat order."""
        return self.evaluate_many(self.space.indices(), n_jobs=n_jobs)

    def noisy_demos(self, index: Index) -> np.ndarray:
        """The noise-enhanced demonstrations at an index, shape (n', T, D), in [mm]."""
        mu, sigma, _ = self.space.params(index)
        rng = np.random.default_rng(_child_seed(self.root_seed, 0, index[0], index[1]))
        return self.noise.apply(self._demos_mm, mu, sigma, rng)

    def _compute(self, index: Index) -> IndexEvaluation:
        mu, sigma, k = self.space.params(index)
        d = self._demos_mm.shape[2]
        if sigma == 0 and not self.noise.keep_original:
            # The noise-free fit shifted by mu on the noised axes (module docstring).
            base = self._noise_free_fit(k)
            shift = np.concatenate([[0.0], mu * self.noise.axis_mask(d)])
            fit = replace(base, means=base.means + shift)
        else:
            data = stack_time_position(self._t, self.noisy_demos(index))  # (m, 1 + D)
            km_seed = _kmeans_seed(_child_seed(self.root_seed, 1, *index))
            fit = self._fit(data, k, km_seed)
        outputs = list(range(1, d + 1))
        path, _ = gmr(fit.weights, fit.means, fit.covariances, self._t[:, None], [0], outputs)
        eud = eudis(path, self._demos_mm)
        return IndexEvaluation(
            index=index,
            mu_noise=mu,
            sigma_noise=sigma,
            n_components=k,
            bic=fit.bic,
            eudis=eud,
            log_likelihood=fit.log_likelihood,
            converged=fit.converged,
            path_mm=path,
            gmm_weights=fit.weights,
            gmm_means=fit.means,
            gmm_covariances=fit.covariances,
        )

    def _fit(self, data: np.ndarray, k: int, km_seed: int) -> FittedGMM:
        return fit_gmm(
            data,
            k,
            random_state=km_seed,
            reg_covar=self.reg_covar,
            max_iter=self.max_iter,
            tol=self.tol,
        )

    def _noise_free_fit(self, k: int) -> FittedGMM:
        """The fit of the noise-free data (its noise copies, unshifted) with K = k."""
        fit = self._noise_free.get(k)
        if fit is None:
            copies = np.concatenate([self._demos_mm] * self.noise.copies)
            data = stack_time_position(self._t, copies)
            fit = self._fit(data, k, _kmeans_seed(_child_seed(self.root_seed, 2, k)))
            self._noise_free[k] = fit
        return fit

    def __getstate__(self) -> dict[str, object]:
        # Workers get the configuration, not the cache.
        state = self.__dict__.copy()
        state["_cache"] = {}
        state["_fits"] = {}
        state["_noise_free"] = {}
        return state


def _evaluate_chunk(evaluator: IndexEvaluator, chunk: Sequence[Index]) -> list[IndexEvaluation]:
    with single_threaded():
        return [evaluator.evaluate(idx) for idx in chunk]


def _key(index: Index) -> Index:
    """An index as a tuple of three ints (it may come as a list or with numpy integers)."""
    return (int(index[0]), int(index[1]), int(index[2]))


class Objective:
    """A criterion over the index space, as an optimiser sees it.

    Calling it with an index returns the criterion value (lower is better; ``inf`` for
    an index that violates the clearance constraint). It charges each distinct index
    once, and refuses new indices beyond ``max_evaluations`` with :class:`BudgetExhausted`.

    Build it with :func:`make_objective`.
    """

    def __init__(
        self,
        evaluator: IndexEvaluator,
        criterion: str | Criterion,
        *,
        stats: TableStats | None,
        theta: float | None = None,
        max_evaluations: int | None = None,
        reference: Sequence[Index] = (),
        mode: str = "lazy",
    ) -> None:
        self.criterion_spec = get_criterion(criterion)
        if theta is not None and evaluator.clearance is None:
            raise InvalidInputError(
                "a clearance threshold theta needs an evaluator built with a clearance function"
            )
        self.evaluator = evaluator
        self.space = evaluator.space
        self.criterion = self.criterion_spec.name
        #: Statistics of the reference sample, for criteria that use them.
        self.stats = stats if self.criterion_spec.uses_stats else None
        self.theta = theta
        self.max_evaluations = max_evaluations
        self.mode = mode
        # Values by index tuple, in charging order: a search looks again at indices it has
        # charged ~25 times as often as at new ones, and a hit here skips the grid check.
        self._charged: dict[Index, float] = {}
        self._least_finite: float | None = None
        self.reference = tuple(reference)
        for idx in self.reference:
            self.space.check(idx)
            self._charge(_key(idx), self.value_of(evaluator.evaluate(idx)))
        finite = [v for v in self._charged.values() if np.isfinite(v)]
        spread = float(np.std(finite)) if len(finite) >= 2 else 0.0
        #: Spread of the criterion over the reference sample: the unit of SA temperatures.
        self.scale = spread if spread > 0 else 1.0

    def value_of(self, ev: IndexEvaluation) -> float:
        """Criterion value of an evaluation, ``inf`` if it violates the constraint."""
        if self.theta is not None and (ev.clearance is None or ev.clearance < self.theta):
            return float("inf")
        return self.criterion_spec(ev, self.stats)

    @property
    def sf(self) -> float | None:
        """sf over the reference sample (eq. 23) for criteria that use statistics."""
        if self.stats is None or not np.isfinite(self.stats.sf):
            return None
        return self.stats.sf

    def _charge(self, key: Index, value: float) -> None:
        """Record the value of a checked index, ``key`` its tuple of ints."""
        self._charged[key] = value
        if math.isfinite(value) and (self._least_finite is None or value < self._least_finite):
            self._least_finite = value

    def __call__(self, index: Index) -> float:
        try:
            value = self._charged.get(index)
        except TypeError:  # an unhashable index (a list): the checked path below
            value = None
        if value is not None:
            return value
        self.space.check(index)
        key = _key(index)
        value = self._charged.get(key)
        if value is None:
            if self.max_evaluations is not None and len(self._charged) >= self.max_evaluations:
                raise BudgetExhausted(f"budget of {self.max_evaluations} distinct evaluations used")
            value = self.value_of(self.evaluator.evaluate(index))
            self._charge(key, value)
        return value

    @property
    def n_evaluations(self) -> int:
        """Distinct indices charged so far (the reference sample included)."""
        return len(self._charged)

    @property
    def least_finite_value(self) -> float | None:
        """The least finite value charged so far, ``None`` if there is none."""
        return self._least_finite

    def known_values(self) -> np.ndarray:
        """Values of every charged index, shape (n_evaluations,)."""
        return np.fromiter(self._charged.values(), dtype=np.float64)


def make_objective(
    evaluator: IndexEvaluator,
    criterion: str | Criterion = "ibe",
    *,
    mode: str = "lazy",
    rng: int | np.random.Generator,
    sf_sample: int = 15,
    theta: float | None = None,
    max_evaluations: int | None = None,
    n_jobs: int = 1,
) -> Objective:
    """Build an objective in eager or lazy mode.

    Args:
        evaluator: Evaluates indices.
        criterion: A registered criterion name (``"bic"``, ``"eudis"``, ``"lnk-bic"``,
            ``"ibe"``, ``"ibe-z"``, ...), a ``module:attr`` path, or a Criterion.
        mode: ``"eager"`` evaluates the whole table first and takes the reference
            statistics (sf, the z-scores) over it (the paper's Table 2 inputs);
            ``"lazy"`` takes them from a random sample of ``sf_sample`` indices and
            evaluates only what the search visits. The sample is charged to the optimiser.
        rng: Draws the lazy sample.
        sf_sample: Size of the lazy sample (>= 2).
        theta: Clearance threshold in [m] for the constrained IBE; ``None`` for none.
        max_evaluations: Budget of distinct indices, the sample included.
        n_jobs: Worker processes for the eager table or the sample.
    """
    space = evaluator.space
    if mode == "eager":
        reference = list(space.indices())
    elif mode == "lazy":
        if not 2 <= sf_sample <= space.size:
            raise InvalidInputError(
                f"sf_sample must be between 2 and the space size {space.size}, got {sf_sample}"
            )
        picks = as_rng(rng).choice(space.size, size=sf_sample, replace=False)
        reference = [space.unflat(int(f)) for f in np.sort(picks)]
    else:
        raise InvalidInputError(f"mode must be 'eager' or 'lazy', got {mode!r}")
    if max_evaluations is not None and max_evaluations < len(reference):
        raise InvalidInputError(
            f"max_evaluations={max_evaluations} is smaller than the {len(reference)} indices "
            f"the {mode} mode evaluates up front"
        )
    spec = get_criterion(criterion)
    evaluations = evaluator.evaluate_many(reference, n_jobs=n_jobs)
    stats = TableStats.of(evaluations) if spec.uses_stats else None
    return Objective(
        evaluator,
        spec,
        stats=stats,
        theta=theta,
        max_evaluations=max_evaluations,
        reference=reference,
        mode=mode,
    )
