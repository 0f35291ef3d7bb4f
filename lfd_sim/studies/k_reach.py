"""How far past the default K grid a criterion's choice lies on LASA: the reach study.

The LASA protocol holds every method that chooses K to the shipped cases' rule (at most
10 % of its fits at the grid's upper bound, 171). A method above it is bound by the grid,
and the table alone cannot say how far its choice would go. This study says it, at a
cost a reproduction can afford: per shape, the protocol's training demonstrations (in m),
noise-free, one fit per K on :func:`reach_grid` (the default grid's rule continued to
K = 500), and each criterion's least K by an exhaustive search
(:func:`lfd_sim.learning.learn_path`, ``optimiser="exhaustive"``: the literal IBE's sf
over the whole table, the paper's form). The seed is the protocol's first repetition's.

This is the noise-free choice; the protocol's rows search the noise grid too, so their K
may differ. File: ``OUT/datasets/lasa/reach.json``, redone when its version, the package
versions or the shapes change.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lfd_sim.bench.sweep import pooled
from lfd_sim.learning import SearchSpace, learn_path, single_threaded
from lfd_sim.learning.learn import K_GRID, k_grid
from lfd_sim.report.evaluation import REACH_FILE, REACH_VERSION, read_reach
from lfd_sim.results.episodes import write_atomic
from lfd_sim.studies.datasets import Shape, load_lasa
from lfd_sim.studies.evaluate import repetition_seed, training_demos
from lfd_sim.versions import versions

#: The criteria whose noise-free choice is measured: the likelihood ones, Eudis and the
#: literal IBE (in m, the protocol's unit), the criteria the protocol runs on one fit each.
REACH_CRITERIA = ("bic", "aic", "eudis", "lnk-bic", "ibe")
#: The greatest K measured (LASA's 4 training demonstrations hold 800 points).
REACH_TOP = 500


def reach_grid(top: int = REACH_TOP) -> tuple[int, ...]:
    """The default grid's rule continued to ``top`` (:func:`lfd_sim.learning.learn.k_grid`;
    the default grid's Ks are its first ``len(K_GRID)``)."""
    return k_grid(top)


def shape_reach(shape: Shape, criteria: Sequence[str], ks: tuple[int, ...]) -> dict[str, int]:
    """Each criterion's least K on ``shape``'s training demonstrations, noise-free."""
    train = training_demos(shape)
    seed = repetition_seed(shape.name, 0)  # the protocol's first repetition's
    space = SearchSpace((0.0,), (0.0,), ks)
    with single_threaded():
        return {
            c: learn_path(
                train, criterion=c, optimiser="exhaustive", space=space, seed=seed
            ).n_components
            for c in criteria
        }


def _one(name: str, criteria: Sequence[str], ks: tuple[int, ...]) -> dict[str, int]:
    return shape_reach(load_lasa(name), criteria, ks)


def reach_summary(
    least: dict[str, dict[str, int]], grid_top: int, criteria: Sequence[str]
) -> dict[str, Any]:
    """Per criterion, from ``least`` (shape -> criterion -> least K): the median, least
    and greatest K over shapes and the shapes whose K lies past ``grid_top``."""
    out: dict[str, Any] = {}
    for c in criteria:
        ks = np.array([least[s][c] for s in least])
        out[c] = {
            "median_k": float(np.median(ks)),
            "k_span": [int(ks.min()), int(ks.max())],
            "past_grid": [int((ks > grid_top).sum()), int(ks.size)],
        }
    return out


def _measure(
    shapes: Sequence[str], criteria: Sequence[str], ks: tuple[int, ...], workers: int
) -> dict[str, dict[str, int]]:
    """Each shape's least K per criterion on ``ks``, in ``shapes``' order."""
    tasks = [(name, tuple(criteria), ks) for name in shapes]
    least: dict[str, dict[str, int]] = {}
    done = (
        pooled(_one, tasks, workers)
        if workers > 1 and len(tasks) > 1
        else ((i, _one(*task)) for i, task in enumerate(tasks))
    )
    for i, chosen in done:
        least[shapes[i]] = chosen
    return {name: least[name] for name in shapes}


def reach_study(
    shapes: Sequence[str],
    out: Path,
    workers: int = 1,
    criteria: Sequence[str] = REACH_CRITERIA,
    top: int = REACH_TOP,
) -> Path:
    """Measure the reach on the LASA ``shapes`` into ``out / REACH_FILE``, unless a file of
    this version, these package versions, shapes, criteria and grid is there (its summary is
    recounted, without refitting, when the default grid's top has changed).

    Returns:
        The file.
    """
    path = out / REACH_FILE
    ks = reach_grid(top)
    key = {
        "version": REACH_VERSION,
        "versions": versions(),
        "shapes": list(shapes),
        "criteria": list(criteria),
        "k_values": list(ks),
    }
    on_file = read_reach(out)
    if on_file is not None and {k: on_file.get(k) for k in key} == key:
        if on_file.get("grid_top") == K_GRID[-1]:
            return path
        # The same fits, counted against another default grid's top: only the summary moves.
        least = on_file["least_k"]
    else:
        least = _measure(shapes, criteria, ks, workers)
    record = {
        **key,
        "grid_top": K_GRID[-1],
        "least_k": least,
        "criteria_summary": reach_summary(least, K_GRID[-1], criteria),
    }
    out.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(record, indent=1))
    return path
