"""When a study file on disk still stands for today's code: a key of what its numbers
depend on, stamped into the file and compared before a reproduction reuses it.

A sweep's cells carry their package versions and case hash, and a resumed sweep reruns
the stale ones (:func:`lfd_sim.bench.sweep.is_current`). A study file (optimisers, sf,
units) is one table over seeds; before this key, it was reused whenever it existed at the
requested size, so a change of a default (the EM's tolerance, the budget share, a
method's parameters) left the old study in the report. The key holds:

- the package versions results depend on (:func:`lfd_sim.versions.versions`);
- a digest of every case spec the study covers;
- a digest of the code's defaults (:func:`code_defaults`): the evaluator's and the fit's
  default arguments, the fit, criterion and optimiser versions, the budget constants and
  every registered method's parameters;
- the study's size (seeds or runs).
"""

from __future__ import annotations

import inspect
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from lfd_sim.bench.cache import digest
from lfd_sim.bench.methods import METHODS
from lfd_sim.learning import IndexEvaluator, fit_gmm, make_optimiser
from lfd_sim.learning.mixture.gmm import FIT_VERSION
from lfd_sim.learning.search import budget
from lfd_sim.learning.search.criteria import CRITERIA, get_criterion
from lfd_sim.learning.search.optimisers import OPTIMISERS
from lfd_sim.results.episodes import write_atomic
from lfd_sim.task.spec import CaseSpec
from lfd_sim.versions import versions

#: The field of a study file that holds its key.
KEY_FIELD = "key"


def _defaults_of(fn: Callable[..., Any]) -> dict[str, str]:
    """A callable's default arguments, as text."""
    return {
        name: repr(p.default)
        for name, p in inspect.signature(fn).parameters.items()
        if p.default is not inspect.Parameter.empty
    }


def code_defaults() -> dict[str, Any]:
    """The code's defaults a study's numbers depend on (besides versions and case files)."""
    return {
        "evaluator": _defaults_of(IndexEvaluator),
        "fit_gmm": _defaults_of(fit_gmm),
        "fit_version": FIT_VERSION,
        "budget": {"sf_sample": budget.SF_SAMPLE, "share": budget.BUDGET_SHARE},
        "criteria": {name: get_criterion(name).version for name in CRITERIA},
        "optimisers": {name: make_optimiser(name).version for name in OPTIMISERS},
        # A method's parameters, not its one-line description.
        "methods": {
            label: {k: v for k, v in asdict(method).items() if k != "description"}
            for label, method in METHODS.items()
        },
    }


#: Demonstration fields added after studies were keyed, each left out of a case's digest
#: at its default (as the demonstration hash leaves them out): a case that does not use
#: them keys as it did before they existed, and its studies stay fresh.
LATER_DEMO_FIELDS: dict[str, object] = {"alt_via": (), "routes": 0.0}


def case_fields(case: CaseSpec) -> dict[str, Any]:
    """The case spec as a dict, for its digest, without :data:`LATER_DEMO_FIELDS` at
    their defaults."""
    fields = asdict(case)
    demos = fields["demos"]
    for name, default in LATER_DEMO_FIELDS.items():
        if demos[name] == default:
            del demos[name]
    return fields


def study_key(cases: Sequence[CaseSpec], size: int) -> dict[str, Any]:
    """The key of a study of ``cases`` at ``size`` (seeds or runs) made by this code.

    A case enters by a digest of its whole spec, not only of its file's content
    (``content_hash``): a spec changed in code (a narrower K range, say) is another case.
    """
    return {
        "versions": versions(),
        "cases": {case.id: digest(case_fields(case)) for case in cases},
        "defaults": digest(code_defaults()),
        "size": size,
    }


def is_fresh(path: Path, key: dict[str, Any]) -> bool:
    """Whether the study file at ``path`` exists and carries ``key`` (a file from before
    keys existed, or unreadable, is stale: the study is redone)."""
    try:
        study = json.loads(path.read_text())
    except (OSError, ValueError):
        return False
    return isinstance(study, dict) and study.get(KEY_FIELD) == key


def stamp(path: Path, key: dict[str, Any]) -> None:
    """Write ``key`` into the study file at ``path`` (atomically, the rest unchanged)."""
    study = json.loads(path.read_text())
    study[KEY_FIELD] = key
    write_atomic(path, json.dumps(study, indent=2))
