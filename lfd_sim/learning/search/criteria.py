"""Selection criteria, registered by name: BIC, AIC, Eudis (eq. 21), ln K * BIC, the literal
IBE (eq. 22, with sf of eq. 23) and the scale-free ``ibe-z``; users add their own.

A criterion maps one evaluated index (K, BIC, Eudis, clearance) and the statistics of the
reference sample it is judged against (:class:`TableStats`) to a number, lower is better.
The reference sample is the one sf uses: the charged random sample of a lazy search, the
whole table of an exhaustive one.

Units. The shipped cases learn with positions in millimetres and time in steps, but a
change of unit must not change what a criterion picks unless the criterion itself says
so. Fits are equivariant (:mod:`.gmm`): with positions scaled by s and time by s_t,
BIC shifts by the constant 2 m (3 ln s + ln s_t) (m fitted points; 41,447 for mm -> m at
m = 1000) and Eudis scales by s. Hence:

- ``bic``, ``aic`` and ``eudis`` pick the same index in any unit (AIC = -2 ln L + 2 p
  shifts by the same constant as BIC);
- ``ibe-z`` = z(BIC) + z(ln K) + z(Eudis), each term standardised over the reference
  sample, is invariant too (a z-score ignores shifts and scales);
- ``lnk-bic`` and the literal ``ibe`` are not: the shift c becomes a penalty c ln K
  (divided by sf for IBE), so the unit of length decides how much K is penalised.
"""

from __future__ import annotations

import importlib
import math
import os
import re
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np

from lfd_sim.errors import InvalidInputError, did_you_mean
from lfd_sim.learning.mixture.gmm import n_free_parameters


class Scored(Protocol):
    """What a criterion reads of an evaluated index (an ``IndexEvaluation``)."""

    @property
    def n_components(self) -> int: ...
    @property
    def bic(self) -> float: ...
    @property
    def eudis(self) -> float: ...
    @property
    def clearance(self) -> float | None: ...
    @property
    def log_likelihood(self) -> float: ...


def eudis(path: np.ndarray, demos: np.ndarray) -> float:
    """Summed Euclidean distance between a path and every demonstration (eq. 21).

    Args:
        path: Reproduced path, shape (T, D), in the demonstrations' unit ([mm] for cases).
        demos: Noise-free demonstrations, shape (n, T, D), same unit.

    Returns:
        sum_i sum_j ||path_j - demo_ij||, in that unit.
    """
    if demos.ndim != 3 or path.shape != demos.shape[1:]:
        raise InvalidInputError(
            "path must have shape (T, D) matching demos (n, T, D); "
            f"got {path.shape} and {demos.shape}"
        )
    return float(np.linalg.norm(demos - path[None], axis=2).sum())


def scaling_factor(bics: np.ndarray, eudises: np.ndarray) -> float:
    """sf = std(BIC) / std(Eudis) over a set of evaluated indices (eq. 23).

    Raises:
        InvalidInputError: fewer than two values, or Eudis constant over the sample
            (sf would be infinite: evaluate a more varied sample).
    """
    bics = np.asarray(bics, dtype=np.float64)
    eudises = np.asarray(eudises, dtype=np.float64)
    finite = np.isfinite(bics) & np.isfinite(eudises)
    if finite.sum() < 2:
        raise InvalidInputError(
            "sf needs at least 2 evaluated indices with finite BIC and Eudis, "
            f"got {int(finite.sum())}"
        )
    s_bic, s_eud = np.std(bics[finite]), np.std(eudises[finite])
    if s_eud <= 0 or s_bic <= 0:
        raise InvalidInputError(
            f"sf = std(BIC)/std(Eudis) is undefined: std(BIC)={s_bic:.3g}, std(Eudis)={s_eud:.3g}; "
            "the sample of indices is too uniform, enlarge it or widen the search ranges"
        )
    return float(s_bic / s_eud)


@dataclass(frozen=True)
class TableStats:
    """Means and standard deviations (population) of BIC, ln K and Eudis over the
    reference sample, and sf = std(BIC) / std(Eudis) (eq. 23).

    ``sf`` is NaN when undefined (a constant column); ``ibe`` refuses it then.
    """

    n: int
    bic_mean: float
    bic_std: float
    lnk_mean: float
    lnk_std: float
    eudis_mean: float
    eudis_std: float
    sf: float

    @classmethod
    def of(cls, evaluations: Sequence[Scored]) -> TableStats:
        """Statistics of evaluated indices (non-finite values left out)."""
        ks = np.array([e.n_components for e in evaluations], dtype=np.float64)
        bics = np.array([e.bic for e in evaluations], dtype=np.float64)
        euds = np.array([e.eudis for e in evaluations], dtype=np.float64)
        ok = np.isfinite(bics) & np.isfinite(euds)
        if ok.sum() < 2:
            raise InvalidInputError(
                "table statistics need at least 2 evaluated indices with finite BIC and "
                f"Eudis, got {int(ok.sum())}"
            )
        lnk, bics, euds = np.log(ks[ok]), bics[ok], euds[ok]
        b_std, e_std = float(np.std(bics)), float(np.std(euds))
        sf = b_std / e_std if b_std > 0 and e_std > 0 else math.nan
        return cls(
            int(ok.sum()),
            float(bics.mean()),
            b_std,
            float(lnk.mean()),
            float(np.std(lnk)),
            float(euds.mean()),
            e_std,
            sf,
        )


def _z(value: float, mean: float, std: float) -> float:
    # A term constant over the sample cannot rank indices: it contributes nothing.
    return (value - mean) / std if std > 0 else 0.0


#: A criterion's function: (evaluated index, reference statistics or None) -> value.
CriterionFn = Callable[[Scored, "TableStats | None"], float]


@dataclass(frozen=True)
class Criterion:
    """A named selection criterion (lower is better).

    Attributes:
        name: Registry name (or the ``module:attr`` path of a user's criterion).
        fn: ``fn(evaluation, stats) -> float``; ``stats`` is None unless ``uses_stats``.
        uses_stats: Needs the reference sample's :class:`TableStats`.
        scale_invariant: Picks the same index whatever the unit of length (documented
            claim, tested for the built-ins); None if unknown (users' criteria).
        version: Bumped when the definition changes results.
        description: One line for help texts and the report.
    """

    name: str
    fn: CriterionFn = field(repr=False)
    uses_stats: bool = False
    scale_invariant: bool | None = None
    version: int = 1
    description: str = ""

    def __call__(self, evaluation: Scored, stats: TableStats | None = None) -> float:
        if self.uses_stats and stats is None:
            raise InvalidInputError(
                f"criterion {self.name!r} needs the statistics of a reference sample of "
                "indices (TableStats); build the objective with make_objective"
            )
        return float(self.fn(evaluation, stats if self.uses_stats else None))


def _ibe(ev: Scored, stats: TableStats | None) -> float:
    sf = stats.sf if stats is not None else math.nan
    if not (np.isfinite(sf) and sf > 0):
        raise InvalidInputError(
            f"IBE needs a positive finite scaling factor sf, got {sf!r}: std(BIC) or "
            "std(Eudis) is zero over the reference sample; enlarge it or widen the ranges"
        )
    return float(np.log(ev.n_components) * ev.bic / sf + ev.eudis)


def _ibe_z(ev: Scored, stats: TableStats | None) -> float:
    assert stats is not None
    return (
        _z(ev.bic, stats.bic_mean, stats.bic_std)
        + _z(float(np.log(ev.n_components)), stats.lnk_mean, stats.lnk_std)
        + _z(ev.eudis, stats.eudis_mean, stats.eudis_std)
    )


_REGISTRY: dict[str, Criterion] = {}


def register_criterion(
    name: str,
    fn: CriterionFn | Criterion,
    *,
    uses_stats: bool = True,
    scale_invariant: bool | None = None,
    description: str = "",
    overwrite: bool = False,
) -> Criterion:
    """Register a criterion under ``name`` (usable as a method criterion and in searches).

    Args:
        name: Registry name: letters, digits, ``-`` and ``_``.
        fn: ``fn(evaluation, stats) -> float`` (lower is better), or a :class:`Criterion`.
            ``evaluation`` has ``n_components``, ``bic``, ``eudis``, ``clearance``;
            ``stats`` is the reference sample's :class:`TableStats`.
        uses_stats: Whether ``fn`` reads ``stats`` (else it gets None).
        scale_invariant: Your claim, shown in listings; None if unknown.
        description: One line.
        overwrite: Allow replacing a registered name (never a built-in).

    Raises:
        InvalidInputError: bad name, not callable, or a name already taken.

    Note:
        Worker processes import lfd-sim afresh: a criterion registered at run time in
        your process is unknown there. For sweeps name it by ``module:attr`` instead.
    """
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][\w-]*", name):
        raise InvalidInputError(
            f"a criterion name is letters, digits, '-' and '_' starting with a letter, got {name!r}"
        )
    if name in _REGISTRY and (not overwrite or name in BUILTIN_CRITERIA):
        raise InvalidInputError(
            f"criterion {name!r} is already registered; pick another name"
            + ("" if name in BUILTIN_CRITERIA else " or pass overwrite=True")
        )
    if isinstance(fn, Criterion):
        criterion = Criterion(
            name, fn.fn, fn.uses_stats, fn.scale_invariant, fn.version, fn.description
        )
    elif callable(fn):
        criterion = Criterion(name, fn, uses_stats, scale_invariant, 1, description)
    else:
        raise InvalidInputError(
            f"criterion {name!r} must be callable as fn(evaluation, stats), got {fn!r}"
        )
    _REGISTRY[name] = criterion
    return criterion


def _aic(ev: Scored, stats: TableStats | None) -> float:
    # Akaike's criterion of the same fit: -2 ln L + 2 p, p the free parameters of a
    # full-covariance GMM over (t, x, y, z).
    return float(-2.0 * ev.log_likelihood + 2.0 * n_free_parameters(ev.n_components, 4))


for _c in (
    Criterion("bic", lambda ev, _: float(ev.bic), False, True, 1, "BIC (eq. 20)"),
    Criterion("aic", _aic, False, True, 1, "AIC: -2 ln L + 2 p (Akaike), the same fits as BIC"),
    Criterion("eudis", lambda ev, _: float(ev.eudis), False, True, 1, "Eudis (eq. 21)"),
    Criterion(
        "lnk-bic",
        lambda ev, _: float(np.log(ev.n_components) * ev.bic),
        False,
        False,
        1,
        "ln K * BIC",
    ),
    Criterion("ibe", _ibe, True, False, 1, "ln K * BIC / sf + Eudis (eq. 22-23), literal"),
    Criterion("ibe-z", _ibe_z, True, True, 1, "z(BIC) + z(ln K) + z(Eudis) over the sf sample"),
):
    _REGISTRY[_c.name] = _c

#: The built-in criteria, in the order reports list them.
BUILTIN_CRITERIA: tuple[str, ...] = tuple(_REGISTRY)
#: Kept for callers of the first API: the built-in names.
CRITERIA = BUILTIN_CRITERIA
_PATH = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")


def registered_criteria() -> tuple[str, ...]:
    """Names of every registered criterion (built-ins first)."""
    return tuple(_REGISTRY)


def get_criterion(name: str | Criterion) -> Criterion:
    """The criterion a name denotes: a registered name or a ``module:attr`` path.

    A ``module:attr`` path names a :class:`Criterion` or a function
    ``fn(evaluation, stats) -> float`` (then taken to use the statistics); the current
    directory is importable, as with ``python -m``.

    Raises:
        InvalidInputError: unknown name ("did you mean" and the registered names),
            a module that cannot be imported, or an attribute that is not callable.
    """
    if isinstance(name, Criterion):
        return name
    found = _REGISTRY.get(name)
    if found is not None:
        return found
    if isinstance(name, str) and _PATH.match(name):
        return _import_criterion(name)
    raise InvalidInputError(
        f"unknown criterion {name!r}; {did_you_mean(name, _REGISTRY)}"
        f"registered criteria: {', '.join(_REGISTRY)} "
        "(or a module:attr path to your own, see lfd_sim.learning.register_criterion)"
    )


def _import_criterion(path: str) -> Criterion:
    module_name, _, attr = path.partition(":")
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        target = getattr(importlib.import_module(module_name), attr)
    except ImportError as exc:
        raise InvalidInputError(
            f"criterion {path!r}: cannot import {module_name!r} ({exc})"
        ) from None
    except AttributeError:
        raise InvalidInputError(
            f"criterion {path!r}: module {module_name!r} has no attribute {attr!r}"
        ) from None
    if isinstance(target, Criterion):
        return Criterion(
            path,
            target.fn,
            target.uses_stats,
            target.scale_invariant,
            target.version,
            target.description,
        )
    if callable(target) and not isinstance(target, type) and not hasattr(target, "fit"):
        return Criterion(path, target, True, None, 1, f"user criterion {path}")
    raise InvalidInputError(
        f"criterion {path!r} is not callable as fn(evaluation, stats) -> float "
        f"(got {type(target).__name__})"
    )


def is_criterion_path(path: str) -> bool:
    """Whether ``module:attr`` names a criterion (a Criterion or a plain function)."""
    try:
        _import_criterion(path)
    except InvalidInputError:
        return False
    return True


def criterion_value(
    name: str,
    n_components: int,
    bic: float,
    eudis_mm: float,
    sf: float | None = None,
    stats: TableStats | None = None,
    log_likelihood: float = math.nan,
) -> float:
    """Value of a named criterion for plain numbers (lower is better).

    Args:
        name: A registered criterion name or ``module:attr`` path.
        n_components: K (>= 2).
        bic: BIC of the fit, eq. 20.
        eudis_mm: Eudis of the reproduced path, eq. 21.
        sf: Scaling factor for ``"ibe"`` when no ``stats`` are given.
        stats: Reference statistics, for criteria that use them.
        log_likelihood: Total ln L of the fit, for ``aic`` (NaN, the default, gives NaN).
    """
    criterion = get_criterion(name)
    if sf is not None:
        base = stats or TableStats(0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, math.nan)
        stats = replace(base, sf=float(sf))
    ev = _Plain(int(n_components), float(bic), float(eudis_mm), None, float(log_likelihood))
    if criterion.uses_stats and stats is None:
        raise InvalidInputError(
            f"criterion {criterion.name!r} needs sf or the reference statistics (stats=)"
        )
    return criterion(ev, stats)


@dataclass(frozen=True)
class _Plain:
    n_components: int
    bic: float
    eudis: float
    clearance: float | None
    log_likelihood: float = math.nan
