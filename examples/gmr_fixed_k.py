"""A plug-in learner wrapping a third-party package: the ``gmr`` package's GMM/GMR with a
fixed number of components, no noise and no search.

    lfd-sim bench --case case1_conveyor --seeds 4 --methods examples.gmr_fixed_k:Learner,bic \\
        --out results/plugin

It fits a GMM with K components on (t, x, y, z) of the demonstrations (t in [0, 1]),
reproduces the mean path by GMR, and adapts it to the grasp point by an offset that
fades out linearly along the path, so the path starts at ``context.start`` and still ends
at the demonstrated release point.
"""

from __future__ import annotations

import numpy as np
from gmr import GMM

from lfd_sim.bench.learners import LearnerContext
from lfd_sim.learning import DemonstrationSet


class Learner:
    """GMM/GMR with a fixed K (the ``gmr`` package), start shifted to the grasp point."""

    def __init__(self, n_components: int = 8) -> None:
        self.n_components = n_components

    def fit(self, demos: DemonstrationSet, context: LearnerContext) -> np.ndarray:
        positions = demos.positions  # (n, T, 3) [m]
        n, t_steps, _ = positions.shape
        t = np.linspace(0.0, 1.0, t_steps)
        samples = np.column_stack([np.tile(t, n), positions.reshape(-1, 3)])  # (n T, 4)
        gmm = GMM(n_components=self.n_components, random_state=context.seed)
        gmm.from_samples(samples)
        path = gmm.predict(np.array([0]), t[:, None])  # (T, 3)
        fade = (1.0 - t)[:, None]  # 1 at the start, 0 at the release point
        return path + fade * (context.start - path[0])
