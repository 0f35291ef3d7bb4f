"""The paper's method (numpy, scipy and scikit-learn only; never MuJoCo).

Noise strategy, GMM (K-means + EM, unit-equivariant), GMR, the criteria registry (BIC,
Eudis, ln K * BIC, the literal IBE, the scale-free ibe-z, users' own), the index space
and its evaluator, the optimisers (exhaustive, random, SA, SA with mutation, SA-RL), the
B-spline cut-in, path metrics, and :func:`learn_path` for anyone's demonstrations.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfd_sim._lazy import attach

if TYPE_CHECKING:
    from lfd_sim.learning.data.demos import DemonstrationSet, stack_time_position
    from lfd_sim.learning.data.noise import NoiseStrategy
    from lfd_sim.learning.data.synthetic import HandMotionModel, synthetic_demonstrations
    from lfd_sim.learning.learn import LearnedPath, as_demo_array, default_space, learn_path
    from lfd_sim.learning.mixture.gmm import (
        DEFAULT_REG_COVAR,
        FittedGMM,
        bic,
        fit_gmm,
        n_free_parameters,
    )
    from lfd_sim.learning.mixture.gmr import gmr
    from lfd_sim.learning.mixture.regressor import GaussianMixtureRegressor
    from lfd_sim.learning.path.cutin import CutIn, cut_in
    from lfd_sim.learning.path.geometry import (
        Box,
        ClearanceFunction,
        Cylinder,
        Sphere,
        min_clearance,
    )
    from lfd_sim.learning.path.metrics import (
        curvature,
        curvature_at_scale,
        demo_variance,
        even_in_length,
        integrated_squared_jerk,
        path_length,
        reproduction_variance,
        summarise_path,
    )
    from lfd_sim.learning.path.start_adaptation import (
        START_ADAPTATIONS,
        linear_blend,
        straight_join,
    )
    from lfd_sim.learning.search.budget import budget
    from lfd_sim.learning.search.criteria import (
        BUILTIN_CRITERIA,
        CRITERIA,
        Criterion,
        TableStats,
        criterion_value,
        eudis,
        get_criterion,
        register_criterion,
        registered_criteria,
        scaling_factor,
    )
    from lfd_sim.learning.search.evaluator import (
        IndexEvaluation,
        IndexEvaluator,
        Objective,
        make_objective,
    )
    from lfd_sim.learning.search.optimisers import (
        OPTIMISERS,
        SARL,
        Exhaustive,
        Optimiser,
        RandomSearch,
        SARLPolish,
        SearchResult,
        SimulatedAnnealing,
        TraceStep,
        make_optimiser,
        sa_with_mutation,
    )
    from lfd_sim.learning.search.space import Index, SearchSpace
    from lfd_sim.learning.threads import single_threaded

__getattr__, __dir__ = attach(__name__, __file__)

__all__ = [
    "BUILTIN_CRITERIA",
    "CRITERIA",
    "DEFAULT_REG_COVAR",
    "OPTIMISERS",
    "SARL",
    "START_ADAPTATIONS",
    "Box",
    "ClearanceFunction",
    "Criterion",
    "CutIn",
    "Cylinder",
    "DemonstrationSet",
    "Exhaustive",
    "FittedGMM",
    "GaussianMixtureRegressor",
    "HandMotionModel",
    "Index",
    "IndexEvaluation",
    "IndexEvaluator",
    "LearnedPath",
    "NoiseStrategy",
    "Objective",
    "Optimiser",
    "RandomSearch",
    "SARLPolish",
    "SearchResult",
    "SearchSpace",
    "SimulatedAnnealing",
    "Sphere",
    "TableStats",
    "TraceStep",
    "as_demo_array",
    "bic",
    "budget",
    "criterion_value",
    "curvature",
    "curvature_at_scale",
    "cut_in",
    "default_space",
    "demo_variance",
    "eudis",
    "even_in_length",
    "fit_gmm",
    "get_criterion",
    "gmr",
    "integrated_squared_jerk",
    "learn_path",
    "linear_blend",
    "make_objective",
    "make_optimiser",
    "min_clearance",
    "n_free_parameters",
    "path_length",
    "register_criterion",
    "registered_criteria",
    "reproduction_variance",
    "sa_with_mutation",
    "scaling_factor",
    "single_threaded",
    "stack_time_position",
    "straight_join",
    "summarise_path",
    "synthetic_demonstrations",
]
