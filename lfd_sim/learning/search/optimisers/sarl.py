"""SA-RL (paper §4.3, Table 1-2, Fig. 6-7): SA global search + Q-learning local search.

After the SA moves at each temperature, a Q-learning agent explores a 5x5 checkerboard
of indices around the best index H found so far, and the best index it meets becomes
the new best (Table 2, "IBE_best <- extract the minimum IBE_agent in RL process").

The paper's bracket is a run of 25 indices along a 1-D index axis. Our index space is a
3-D grid, so the board is the 2-D neighbourhood of H in two of its axes (by default
sigma_noise x K, the axes that shape the fit most; mu_noise is left to SA, since the
paper finds it matters least, §5.3(1)). The window is shifted inside the grid at borders.

Reward. Table 1 rewards 1/IBE. That depends on the unit of the criterion (BIC in mm is
~3e4 with a spread of ~1e3 over the grid, so 1/BIC barely tells indices apart, and in
metres BIC is negative). The agent is rewarded instead with the criterion's own
standardised scale: reward = exp(-(value - v_min) / spread), v_min being the least value
known when the board is entered and spread the criterion's standard deviation over the
reference sample. It is still a positive, decreasing function of the criterion, 1 at the
best known index, and it does not change under a shift or a positive scaling of the
criterion, so the search, like the criteria it optimises, is unit-free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning.search.evaluator import Objective
from lfd_sim.learning.search.optimisers.annealing import SimulatedAnnealing
from lfd_sim.learning.search.optimisers.base import _Recorder
from lfd_sim.learning.search.space import AXES, Index

#: Actions of Table 1: left, right, up, down, as (row, column) steps.
ACTIONS: tuple[tuple[int, int], ...] = ((0, -1), (0, 1), (-1, 0), (1, 0))


@lru_cache(maxsize=64)
def board_moves(n_rows: int, n_cols: int) -> tuple[tuple[tuple[int, ...], ...], ...]:
    """The actions that stay on an n_rows x n_cols board, per cell: ``[r][c]`` is a tuple
    of indices into :data:`ACTIONS`, in their order."""
    return tuple(
        tuple(
            tuple(
                a
                for a, (dr, dc) in enumerate(ACTIONS)
                if 0 <= r + dr < n_rows and 0 <= c + dc < n_cols
            )
            for c in range(n_cols)
        )
        for r in range(n_rows)
    )


def board_window(center: int, n: int, size: int) -> range:
    """Positions of a window of ``size`` (at most n) around ``center``, inside [0, n)."""
    size = min(size, n)
    lo = min(max(center - size // 2, 0), n - size)
    return range(lo, lo + size)


@dataclass
class SARL(SimulatedAnnealing):
    """Simulated annealing with a Q-learning local search.

    Attributes:
        board_size: Side of the checkerboard (5 in the paper).
        board_axes: The two grid axes laid out as rows and columns.
        epsilon: Probability of the greedy action (Table 2: a random action when
            x > epsilon, x uniform in [0, 1], or when all Q are 0).
        alpha: Learning rate.
        gamma: Discount.
        limit_steps: lsn, moves of the RL agent per temperature.
    """

    board_size: int = 5
    board_axes: tuple[str, str] = ("sigma_noise", "n_components")
    epsilon: float = 0.7
    alpha: float = 0.5
    gamma: float = 0.9
    limit_steps: int = 8
    name: str = "sa-rl"

    def __post_init__(self) -> None:
        super().__post_init__()
        if (
            len(self.board_axes) != 2
            or any(a not in AXES for a in self.board_axes)
            or (self.board_axes[0] == self.board_axes[1])
        ):
            raise InvalidInputError(
                f"board_axes must be two distinct names of {AXES}, got {self.board_axes}"
            )
        for name in ("epsilon", "alpha", "gamma"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise InvalidInputError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if self.board_size < 2 or self.limit_steps < 1:
            raise InvalidInputError("board_size must be >= 2 and limit_steps >= 1")

    def _after_temperature(
        self,
        objective: Objective,
        rec: _Recorder,
        rng: np.random.Generator,
        notes: list[str],
        agent: Index,
        agent_value: float,
        t_abs: float,
    ) -> tuple[Index, float]:
        assert rec.best_index is not None
        self._q_learning(objective, rec, rng, rec.best_index, t_abs)
        # The SA agent continues from the best solution found (Table 2's output is the
        # best solution, and the next temperature searches around it).
        return rec.best_index, rec.best_value

    def _q_learning(
        self,
        objective: Objective,
        rec: _Recorder,
        rng: np.random.Generator,
        center: Index,
        t_abs: float,
    ) -> None:
        space = objective.space
        a_row, a_col = (AXES.index(a) for a in self.board_axes)
        rows = board_window(center[a_row], space.shape[a_row], self.board_size)
        cols = board_window(center[a_col], space.shape[a_col], self.board_size)
        n_r, n_c = len(rows), len(cols)
        if n_r * n_c < 2:
            return

        base = list(center)

        def cell_index(r: int, c: int) -> Index:
            idx = base.copy()
            idx[a_row], idx[a_col] = rows[r], cols[c]
            return (idx[0], idx[1], idx[2])

        # Reward: 1/IBE of Table 1 made unit-free (module docstring).
        least = objective.least_finite_value
        v_min = 0.0 if least is None else least
        spread = objective.scale

        def reward(value: float) -> float:
            if not math.isfinite(value):
                return 0.0
            # Capped exponent: an index far better than v_min must not overflow.
            return math.exp(min(-(value - v_min) / spread, 50.0))

        # This loop runs ~500 times a search (once per temperature), mostly over indices
        # already charged: it is the search's own cost, so it reads precomputed moves and
        # bound methods. Its draws and arithmetic are those of Table 2, in that order.
        allowed_at = board_moves(n_r, n_c)
        look, draw, pick = rec.look, rng.random, rng.integers
        epsilon, alpha, gamma = self.epsilon, self.alpha, self.gamma
        # Q-table as lists, one of 4 actions per board cell r * n_c + c: 100 entries read a
        # few at a time (numpy costs more here).
        q = [[0.0] * len(ACTIONS) for _ in range(n_r * n_c)]
        r, c = int(pick(n_r)), int(pick(n_c))  # random start (Fig. 7)
        look(cell_index(r, c), "rl", t_abs)
        for _ in range(self.limit_steps):
            allowed = allowed_at[r][c]
            q_here = q[r * n_c + c]
            if draw() > epsilon or all(q_here[a] == 0 for a in allowed):
                action = allowed[int(pick(len(allowed)))]
            else:
                action = max(allowed, key=q_here.__getitem__)  # the first of equal Qs
            dr, dc = ACTIONS[action]
            nr, nc = r + dr, c + dc
            value = look(cell_index(nr, nc), "rl", t_abs)
            q_next = q[nr * n_c + nc]
            target = reward(value) + gamma * max([q_next[a] for a in allowed_at[nr][nc]])
            q_here[action] += alpha * (target - q_here[action])  # eq. 24
            r, c = nr, nc  # eq. 25
