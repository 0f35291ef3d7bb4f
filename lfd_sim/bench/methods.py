"""Named methods: a criterion, whether noise is searched, and an optimiser; or a learner.

A method label is ``NAME`` (with its default optimiser, SA-RL as in the paper) or
``NAME:OPTIMISER``, e.g. ``ibe:sa`` or ``bic:exhaustive``. The DMP baseline (``dmp``)
searches nothing and takes no optimiser.

A user's criterion is a method too: ``module:attr`` naming a function
``fn(evaluation, stats) -> float`` or a :class:`lfd_sim.learning.Criterion` is searched
like ``ibe`` (noise grid, SA-RL, the charged sf sample).

Plug-in learners (:mod:`lfd_sim.bench.learners`) are methods too: ``module:attr`` (e.g.
``examples.gmr_fixed_k:Learner``) names a class importable from the current directory or
the environment, and a name registered under the entry-point group ``lfd_sim.learners``
is used as is.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from lfd_sim.baselines.trivial import TRIVIAL_LEARNERS
from lfd_sim.bench.learners import PLUGIN_PATH, entry_point, resolve
from lfd_sim.errors import InvalidInputError, did_you_mean
from lfd_sim.learning import OPTIMISERS, SearchSpace
from lfd_sim.learning.search.criteria import is_criterion_path
from lfd_sim.task.spec import CaseSpec


@dataclass(frozen=True)
class Method:
    """How a path is learned.

    Attributes:
        name: Registry name.
        criterion: A registered criterion (``"bic"``, ``"eudis"``, ``"lnk-bic"``,
            ``"ibe"``, ``"ibe-z"``) or a user's ``module:attr`` path.
        noise: Search the case's mu_noise x sigma_noise grid; without, only mu = sigma = 0.
        constrained: Apply the clearance constraint of §5.3 (theta from the case).
        optimiser: Optimiser name.
        description: One line for ``lfd-sim bench --help`` and the summaries.
        learner: ``"gmr"`` (GMM/GMR chosen by a search, then the cut-in), ``"dmp"``
            (a DMP learned from the demos, started at the grasp point; no search) or
            ``"plugin"`` (a user's learner, see :mod:`lfd_sim.bench.learners`),
            ``"path"`` (given carry paths, see :mod:`lfd_sim.bench.given_paths`) or a
            trivial baseline's name (``"mean-demo"``, ``"nearest-demo"``, ``"straight"``,
            see :mod:`lfd_sim.baselines.trivial`), ``"promp"`` (a ProMP conditioned on
            the grasp), ``"gmr-bic"`` (the gmr package's GMM/GMR, K by BIC), ``"dp-gmm"``
            (a Dirichlet-process GMM, :mod:`lfd_sim.baselines.dp_gmm`) or ``"cv-ll"`` (K by
            cross-validated likelihood, :mod:`lfd_sim.baselines.cv_likelihood`).
        plugin: For a plug-in, its ``module:attr`` path; for given paths, their file or
            directory.
        sf_scope: Where a criterion's reference statistics (sf, the z-scores) come from:
            ``"sample"``, a random sample of 15 indices charged to the 15 % budget (the
            sweep's search), or ``"table"``, the whole index table evaluated first, as the
            paper's pseudo-code computes sf (then no budget bounds the method).
        max_seeds: A sweep runs the method on the seeds below this only (None: on all),
            for its cost; the report says so where it tables the method.
        adaptation: How a GMR method's path starts at the grasp: ``"cut-in"`` (the
            paper's B-spline cut-in), or the ablations ``"join"`` (a straight segment to
            the path's start) and ``"blend"`` (the start's offset faded out linearly),
            :mod:`lfd_sim.learning.path.start_adaptation`.
        fixed_k: A GMR path at this K alone (no noise, nothing chosen): the K trade-off
            study's methods (:func:`fixed_k_method`); None searches the case's K range.
    """

    name: str
    criterion: str
    noise: bool
    constrained: bool = False
    optimiser: str = "sa-rl"
    description: str = ""
    learner: str = "gmr"
    plugin: str = ""
    sf_scope: str = "sample"
    max_seeds: int | None = None
    adaptation: str = "cut-in"
    fixed_k: int | None = None

    @property
    def searches(self) -> bool:
        """Whether the method chooses (mu, sigma, K) with an optimiser."""
        return self.learner == "gmr"

    @property
    def label(self) -> str:
        """``NAME`` with the default optimiser, else ``NAME:OPTIMISER``."""
        default = METHODS[self.name].optimiser if self.name in METHODS else self.optimiser
        return self.name if self.optimiser == default else f"{self.name}:{self.optimiser}"

    def space(self, case: CaseSpec) -> SearchSpace:
        """The index space this method searches for a case."""
        ks = (
            (self.fixed_k,)
            if self.fixed_k is not None
            else tuple(range(case.search.k_min, case.search.k_max + 1))
        )
        if not self.noise:
            return SearchSpace((0.0,), (0.0,), ks)
        return SearchSpace(case.search.mu_noise, case.search.sigma_noise, ks)


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "bic",
            "bic",
            noise=False,
            description="BIC only, no noise (the paper's baseline, Tables 4/6)",
        ),
        Method("eudis", "eudis", noise=True, description="Eudis (eq. 21) over the noise grid"),
        Method("lnk-bic", "lnk-bic", noise=True, description="ln K * BIC over the noise grid"),
        Method(
            "ibe",
            "ibe",
            noise=True,
            description="noise + IBE (eq. 22), the paper's method, sf from a 15-index sample",
        ),
        Method(
            "ibe-paper",
            "ibe",
            noise=True,
            sf_scope="table",
            # Seeds 0-9: the sf study's seeds, whose whole tables it shares in the cache;
            # on all 50 seeds it alone would cost ~2.4 h of CPU in the full suite.
            max_seeds=10,
            description="noise + IBE with sf over the whole index table, as the paper's "
            "pseudo-code computes it (no budget; seeds 0-9)",
        ),
        Method(
            "ibe-z",
            "ibe-z",
            noise=True,
            description="noise + scale-free IBE: z(BIC) + z(ln K) + z(Eudis) over the sf sample",
        ),
        Method(
            "ibe-z-nonoise",
            "ibe-z",
            noise=False,
            description="ibe-z without noise (mu = sigma = 0): does the noise strategy help?",
        ),
        Method(
            "ibe-constrained",
            "ibe",
            noise=True,
            constrained=True,
            description="IBE subject to path clearance >= theta (§5.3)",
        ),
        Method(
            "dmp",
            "none",
            noise=False,
            optimiser="none",
            learner="dmp",
            description="DMP baseline (movement_primitives) started at the grasp point",
        ),
        *(
            Method(name, "none", noise=False, optimiser="none", learner=name, description=text)
            for name, text in TRIVIAL_LEARNERS.items()
        ),
        Method(
            "promp",
            "none",
            noise=False,
            optimiser="none",
            learner="promp",
            description="ProMP (movement_primitives) conditioned on the grasp point",
        ),
        Method(
            "aic",
            "aic",
            noise=False,
            description="AIC only, no noise: bic's search with Akaike's penalty 2 p",
        ),
        Method(
            "dp-gmm",
            "none",
            noise=False,
            optimiser="none",
            learner="dp-gmm",
            description="Dirichlet-process GMM (scikit-learn's variational mixture) over "
            "k_max components, K = weights > 0.01, GMR, cut-in",
        ),
        Method(
            "cv-ll",
            "none",
            noise=False,
            optimiser="none",
            learner="cv-ll",
            # Five fits per K evaluated (a median 5.4 s a cell): seeds 0-9, as ibe-paper.
            max_seeds=10,
            description="K by leave-one-demonstration-out likelihood over the budget's Ks "
            "of the range, GMR, cut-in (seeds 0-9)",
        ),
        Method(
            "bic-join",
            "bic",
            noise=False,
            adaptation="join",
            description="bic without the cut-in: a straight segment from the grasp to the "
            "path's start (ablation)",
        ),
        Method(
            "bic-blend",
            "bic",
            noise=False,
            adaptation="blend",
            description="bic without the cut-in: the grasp's offset faded out linearly (ablation)",
        ),
        Method(
            "ibe-z-join",
            "ibe-z",
            noise=True,
            adaptation="join",
            description="ibe-z without the cut-in: a straight segment from the grasp (ablation)",
        ),
        Method(
            "ibe-z-blend",
            "ibe-z",
            noise=True,
            adaptation="blend",
            description="ibe-z without the cut-in: the grasp's offset faded out linearly "
            "(ablation)",
        ),
        Method(
            "gmr-bic",
            "none",
            noise=False,
            optimiser="none",
            learner="gmr-bic",
            # ~32 s of CPU a cell on the calibrated hand's demonstrations (its BIC keeps
            # falling towards K = 60, so the stopping rule rarely stops it): seeds 0-9.
            max_seeds=10,
            description="the gmr package's GMM/GMR, K by BIC over the case's K range, cut-in "
            "(seeds 0-9)",
        ),
    )
}


#: Methods only the full suite runs (``bench --suite full``, the reproduction's sweep):
#: the quick and generalisation suites and the difficulty study leave them out, for
#: their cost alone. Their learning takes a median, over the five cases, of 63.4 s a cell
#: (ibe-paper), 54.5 s (gmr-bic) and 9.2 s (cv-ll) in the compute study
#: (``benchmarks/reproduction/compute.json``: each method alone, lfd-sim 0.3), against
#: 0-8.2 s for each method the suites run (eudis the dearest, bic 2.1 s).
#: gmr-bic fits every K of the case's range with the gmr package's EM, which runs its 100
#: iterations at most K (its stopping rule on the responsibilities is rarely met).
#: ibe-paper evaluates the whole index table of its case (1475 indices over K 2 to 60)
#: before its search, where the sampled methods of the group fit ~25 % of it.
#: cv-ll refits every K it scores once per left-out demonstration. dp-gmm runs in every
#: suite. The cut-in ablations are claim 6's, which reads the full suite: four more
#: methods in the quick suite would add a third to the gate's time.
FULL_SUITE_ONLY: tuple[str, ...] = (
    "gmr-bic",
    "ibe-paper",
    "cv-ll",
    "bic-join",
    "bic-blend",
    "ibe-z-join",
    "ibe-z-blend",
)


def fixed_k_method(k: int) -> Method:
    """The GMM/GMR path at K = ``k`` without noise and without a choice: the one index is
    evaluated (the whole table, so no sample or budget applies), then the cut-in."""
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise InvalidInputError(f"a fixed K is a whole number >= 1, got {k!r}")
    return Method(
        f"fixed-k{k}",
        "bic",
        noise=False,
        sf_scope="table",
        fixed_k=k,
        description=f"the GMR path at K = {k}, no noise, no search (the K trade-off)",
    )


def suite_methods(full: bool = False) -> tuple[Method, ...]:
    """Every method (``full``), or every method but :data:`FULL_SUITE_ONLY`'s: what a
    suite or study runs unless told which."""
    return tuple(m for name, m in METHODS.items() if full or name not in FULL_SUITE_ONLY)


def criterion_method(label: str) -> Method | None:
    """The method of a user's criterion named ``module:attr``, or None if the label
    names no criterion: searched like ``ibe`` (noise grid, SA-RL, the sf sample)."""
    if not PLUGIN_PATH.match(label) or not is_criterion_path(label):
        return None
    return Method(
        name=label,
        criterion=label,
        noise=True,
        description=f"noise + user criterion {label}",
    )


def plugin_method(label: str) -> Method | None:
    """The method of a plug-in label, or None if the label names no plug-in.

    Raises:
        InvalidInputError: a ``module:attr`` label that cannot be imported.
    """
    if PLUGIN_PATH.match(label):
        path = label
    else:
        path = entry_point(label) or ""
        if not path:
            return None
    if not PLUGIN_PATH.match(path):
        return None
    resolve(path)  # fail now, at the boundary, not inside every cell
    return Method(
        name=label,
        criterion="none",
        noise=False,
        optimiser="none",
        learner="plugin",
        plugin=path,
        description=f"plug-in learner {path}",
    )


#: The label of a given path's method (``run --path``, ``bench --paths``).
GIVEN_PATH = "path"


def given_path_method(source: str) -> Method:
    """The method that tracks given carry paths (:mod:`lfd_sim.bench.given_paths`):
    ``source`` is one file, or a directory with one file per seed. Label ``path``."""
    return Method(
        name=GIVEN_PATH,
        criterion="none",
        noise=False,
        optimiser="none",
        learner="path",
        plugin=str(source),
        description=f"given carry paths from {source}",
    )


def parse_method(label: str) -> Method:
    """A method from its label ``NAME`` or ``NAME:OPTIMISER``.

    Raises:
        InvalidInputError: unknown method or optimiser (the message lists valid names).
    """
    name, _, optimiser = label.strip().partition(":")
    if name not in METHODS:
        criterion = criterion_method(label.strip())
        if criterion is not None:
            return criterion

        try:
            plugin = plugin_method(label.strip())
        except InvalidInputError as exc:
            # NAME:OPTIMISER reads as module:attr; a misspelt method name is likelier
            # than a plug-in, so say which method it resembles before why no plug-in.
            hint = did_you_mean(name, METHODS)
            if not hint:
                raise
            raise InvalidInputError(
                f"unknown method {name!r}; {hint}(as a plug-in: {exc})"
            ) from None
        if plugin is not None:
            return plugin
        raise InvalidInputError(
            f"unknown method {name!r}; {did_you_mean(name, METHODS)}"
            f"valid methods: {', '.join(METHODS)} "
            f"(optionally NAME:OPTIMISER with an optimiser of {', '.join(OPTIMISERS)}), "
            "a learner registered under the entry points lfd_sim.learners, or a plug-in "
            "learner as module:Class, or a criterion as module:function"
        )
    if not optimiser:
        return METHODS[name]
    if not METHODS[name].searches:
        raise InvalidInputError(
            f"method {name!r} searches nothing and takes no optimiser; use {name!r} alone"
        )
    if optimiser not in OPTIMISERS:
        raise InvalidInputError(
            f"unknown optimiser {optimiser!r} in {label!r}; {did_you_mean(optimiser, OPTIMISERS)}"
            f"valid optimisers: {', '.join(OPTIMISERS)}"
        )
    return replace(METHODS[name], optimiser=optimiser)
