"""The learning record of a cell: typed, frozen, with the unit in every field name.

A cell's learning stage keeps: the search's choice (GMR methods), the DMP's size or the
plug-in's name, the reproduced path's variance to the demonstrations and its curvature,
and the demonstrations' own spread. In ``episodes.jsonl`` the record is one flat JSON
object (``EpisodeResult.learning``) whose keys are the field names below, prefixed by
their part (``variance_x_mm2``, ``reproduced_curvature_xy_mean_per_m``, ...):
:meth:`LearningRecord.to_dict` writes exactly that object and
:meth:`LearningRecord.from_dict` reads it back, so the committed results stay readable
and a record written now is byte for byte what the dicts wrote before. Parts a cell never
reached (a failure, another kind of method) are None and leave no keys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from lfd_sim.errors import ResultsFileError

AXES = ("x", "y", "z")
PLANES = ("3d", "xy", "xz")


@dataclass(frozen=True)
class AxisValues:
    """One value per axis, in [mm^2] (per-axis variances)."""

    x_mm2: float
    y_mm2: float
    z_mm2: float

    @classmethod
    def of(cls, values: Any) -> AxisValues:
        """From a sequence (x, y, z)."""
        x, y, z = (float(v) for v in values)
        return cls(x, y, z)

    def to_dict(self, prefix: str) -> dict[str, float]:
        """``{PREFIX_x_mm2, PREFIX_y_mm2, PREFIX_z_mm2}``."""
        return {f"{prefix}_{a}_mm2": getattr(self, f"{a}_mm2") for a in AXES}

    @classmethod
    def from_dict(cls, data: dict[str, Any], prefix: str) -> AxisValues | None:
        """The three keys of ``prefix``, or None if absent."""
        if f"{prefix}_x_mm2" not in data:
            return None
        return cls(*(float(data[f"{prefix}_{a}_mm2"]) for a in AXES))


@dataclass(frozen=True)
class PathCurvature:
    """Curvature of a reproduced path (resampled evenly in length), in [1/m]: mean and
    maximum in 3-D and projected on the x-y and x-z planes."""

    mean_3d_per_m: float
    max_3d_per_m: float
    mean_xy_per_m: float
    max_xy_per_m: float
    mean_xz_per_m: float
    max_xz_per_m: float

    def to_dict(self) -> dict[str, float]:
        """``{reproduced_curvature_{3d,xy,xz}_{mean,max}_per_m}``."""
        return {
            f"reproduced_curvature_{p}_{w}_per_m": getattr(self, f"{w}_{p}_per_m")
            for p in PLANES
            for w in ("mean", "max")
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PathCurvature | None:
        """The six keys, or None if absent."""
        if "reproduced_curvature_3d_mean_per_m" not in data:
            return None
        return cls(
            **{
                f"{w}_{p}_per_m": float(data[f"reproduced_curvature_{p}_{w}_per_m"])
                for p in PLANES
                for w in ("mean", "max")
            }
        )


@dataclass(frozen=True)
class SearchRecord:
    """What a GMR method's search chose, and what it cost.

    Attributes:
        index: (i_mu, i_sigma, i_k) in the method's grid.
        mu_noise_mm, sigma_noise_mm: The chosen noise, in [mm].
        n_components: The chosen K.
        bic: BIC of the fit (data in [mm]).
        eudis_mm: Eudis of the reproduced path, in [mm].
        log_likelihood: Total log-likelihood of the fit.
        converged: Whether EM met its tolerance.
        clearance_m: The path's clearance to obstacles, in [m] (constrained IBE only).
        criterion_value: The criterion at the choice (None if nothing was feasible).
        feasible: Whether the choice meets the constraint.
        sf: The scaling factor used (None for criteria without one).
        n_evaluations: Distinct indices evaluated.
        space_size: Indices in the grid.
        budget_exhausted: Whether the search stopped at its budget.
    """

    index: tuple[int, int, int]
    mu_noise_mm: float
    sigma_noise_mm: float
    n_components: int
    bic: float
    eudis_mm: float
    log_likelihood: float
    converged: bool
    clearance_m: float | None
    criterion_value: float | None
    feasible: bool
    sf: float | None
    n_evaluations: int
    space_size: int
    budget_exhausted: bool

    def to_dict(self) -> dict[str, Any]:
        """The flat keys, the index as a list."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["index"] = list(self.index)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SearchRecord | None:
        """The search's keys, or None for a method that searches nothing."""
        if "index" not in data:
            return None
        values = {f.name: data[f.name] for f in fields(cls)}
        i_mu, i_sigma, i_k = (int(i) for i in values["index"])
        values["index"] = (i_mu, i_sigma, i_k)
        return cls(**values)


@dataclass(frozen=True)
class LearningRecord:
    """What a results file keeps of a cell's learning stage.

    Attributes:
        criterion: The method's criterion (None for the DMP and plug-ins).
        search: The GMR search's choice, or None.
        n_weights_per_dim: The DMP's basis functions per axis, or None.
        learner: A plug-in learner's ``module:attr``, or a baseline's name, or None.
        n_components: The K a baseline chose by itself (``gmr-bic``), or None (a GMR
            search's K is in ``search``).
        variance: Per-axis variance between reproduced path and demos [mm^2], or None.
        curvature: The reproduced path's curvature, or None.
        demo_rejections: Demonstrations recorded and rejected (they touched obstacles).
        demo_spread: Per-axis variance of the demos about their mean [mm^2] (the floor
            of ``variance``), or None.
        extra: Keys of a results file this version does not know (kept, and written
            back unchanged).
    """

    criterion: str | None = None
    search: SearchRecord | None = None
    n_weights_per_dim: int | None = None
    learner: str | None = None
    n_components: int | None = None
    variance: AxisValues | None = None
    curvature: PathCurvature | None = None
    demo_rejections: int | None = None
    demo_spread: AxisValues | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def learned(self) -> bool:
        """Whether the method's own learning ran (then ``criterion`` is on file)."""
        return self.search is not None or self.n_weights_per_dim is not None or bool(self.learner)

    @property
    def ibe_first_term_mm(self) -> float | None:
        """ln K * BIC / sf at the choice, in [mm] (IBE's first term), or None."""
        s = self.search
        if s is None or not s.sf or not math.isfinite(s.bic):
            return None
        return math.log(s.n_components) * s.bic / s.sf

    def to_dict(self) -> dict[str, Any]:
        """The flat JSON object of ``EpisodeResult.learning``."""
        out: dict[str, Any] = dict(self.extra)
        if self.learned:
            out["criterion"] = self.criterion
        if self.search is not None:
            out.update(self.search.to_dict())
        if self.n_weights_per_dim is not None:
            out["n_weights_per_dim"] = self.n_weights_per_dim
        if self.learner is not None:
            out["learner"] = self.learner
        if self.n_components is not None and self.search is None:
            out["n_components"] = self.n_components
        if self.variance is not None:
            out.update(self.variance.to_dict("variance"))
        if self.curvature is not None:
            out.update(self.curvature.to_dict())
        if self.demo_rejections is not None:
            out["demo_rejections"] = self.demo_rejections
        if self.demo_spread is not None:
            out.update(self.demo_spread.to_dict("demo_spread"))
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> LearningRecord:
        """Read ``EpisodeResult.learning``; the inverse of :meth:`to_dict`.

        Raises:
            ResultsFileError: a known part present with a missing or malformed key.
        """
        try:
            search = SearchRecord.from_dict(data)
            record = cls(
                criterion=data.get("criterion"),
                search=search,
                n_weights_per_dim=data.get("n_weights_per_dim"),
                learner=data.get("learner"),
                n_components=data.get("n_components") if search is None else None,
                variance=AxisValues.from_dict(data, "variance"),
                curvature=PathCurvature.from_dict(data),
                demo_rejections=data.get("demo_rejections"),
                demo_spread=AxisValues.from_dict(data, "demo_spread"),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ResultsFileError(f"a learning record is malformed ({exc!r})") from None
        known = set(record.to_dict())
        return LearningRecord(
            **{f.name: getattr(record, f.name) for f in fields(record) if f.name != "extra"},
            extra={k: v for k, v in data.items() if k not in known},
        )
