"""What a case *is*, as data: the frozen specs a case file parses into, and the hash of
what its demonstrations depend on. Parsing and checking them is :mod:`lfd_sim.task.case`'s.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field

from lfd_sim.learning.data.synthetic import HandMotionModel


@dataclass(frozen=True)
class ObstacleSpec:
    """A static obstacle. ``kind`` is "box" (size = half extents), "cylinder"
    (size = radius, half height) or "human" (a standing person proxy: size = torso
    radius, height); positions in [m], yaw in [deg]."""

    name: str
    kind: str = "box"
    pos: tuple[float, ...] = (0.0, 0.0, 0.0)
    size: tuple[float, ...] = (0.05, 0.05, 0.05)
    yaw_deg: float = 0.0


@dataclass(frozen=True)
class ConveyorSpec:
    """Belt: centre and half extents in [m]; speed in [m/s] along +y of the world."""

    pos: tuple[float, ...] = (0.45, -0.3, 0.025)
    size: tuple[float, ...] = (0.12, 0.45, 0.025)
    speed: float = 0.0


@dataclass(frozen=True)
class BoxSpec:
    """Packaging box: floor centre [m], inner half extents in x-y [m], wall height [m]."""

    pos: tuple[float, ...] = (-0.05, 0.5, 0.0)
    inner_half: tuple[float, ...] = (0.1, 0.1)
    height: float = 0.08
    wall: float = 0.008


@dataclass(frozen=True)
class DemoSpec:
    """Demonstrator: via-points of the nominal hand path [m] (first = pick point on the
    belt, last = release point above the box), count, spread and human motion model;
    ``outliers``: how many of the ``n`` are failed or hesitant attempts (the last ones,
    :data:`~lfd_sim.learning.data.synthetic.OUTLIER_KINDS` in turn); ``alt_via``: a second
    route from the same pick to the same release, passing an obstacle on its other side
    (empty: the layout has one); ``routes``: the share of the ``n`` that take it
    (:meth:`route`).

    ``outliers``, ``alt_via`` and ``routes`` are left out of the dataclass's repr, which
    the demonstration hash reads: a case without them hashes as it did before the fields
    existed (:func:`demonstration_hash` adds them when they change a demonstration)."""

    via: tuple[tuple[float, ...], ...]
    n: int = 5
    start_jitter_m: float = 0.015
    n_points: int = 200
    motion: HandMotionModel = field(default_factory=HandMotionModel)
    outliers: int = field(default=0, repr=False)
    alt_via: tuple[tuple[float, ...], ...] = field(default=(), repr=False)
    routes: float = field(default=0.0, repr=False)

    @property
    def on_alternative_route(self) -> int:
        """How many of the training set's ``n`` demonstrations take ``alt_via``:
        ``routes * n`` rounded half up (0.2, 0.4 and 0.6 of five: 1, 2 and 3)."""
        return int(math.floor(self.routes * self.n + 0.5)) if self.alt_via else 0

    def route(self, index: int, training: bool = True) -> tuple[tuple[float, ...], ...]:
        """The via-points demonstration ``index`` of a set follows: the first
        :attr:`on_alternative_route` of the training set take ``alt_via``, every other
        one ``via``. Like the outliers, the other route belongs to the training set: a
        held-out set (``training`` False) and the intended path keep the layout's own
        route, so their errors measure one shape."""
        return self.alt_via if training and index < self.on_alternative_route else self.via


@dataclass(frozen=True)
class TestSpec:
    """Test condition: where the object starts, relative to the demos' nominal pick point
    in x-y [m], with a uniform jitter [m]; optionally a takt time [s], the cycle-time
    budget of a production cell (success then also needs cycle time <= takt)."""

    start_offset: tuple[float, ...] = (0.0, 0.0)
    start_jitter_m: float = 0.01
    takt_s: float | None = None


@dataclass(frozen=True)
class SearchSpec:
    """Search ranges: mu_noise and sigma_noise values [mm], K from k_min to k_max,
    noise axes (x, y, z), and the clearance threshold theta [m] of the constrained IBE.

    The default K range, 2 to 60, reaches past every method's choice on the shipped
    cases: at an upper bound of 21, BIC chose K = 21 in 35 % of its cells and Eudis in
    16 % (the bound, not the criterion, decided), while with 60 a probe on cases 1 and 2
    saw BIC choose 23-51 and Eudis 19-56. The ln K criteria sit at K = 2 by construction.
    """

    mu_noise: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    sigma_noise: tuple[float, ...] = (0.0, 1.0, 2.0, 3.0, 4.0)
    k_min: int = 2
    k_max: int = 60
    noise_axes: tuple[bool, bool, bool] = (True, True, True)
    theta_m: float = 0.02


@dataclass(frozen=True)
class PayloadSpec:
    """A loose load on the object: a ball resting in an open cup, the cup being a rim of
    four walls on the object's top face. The ball spills when it leaves the cup.

    Attributes:
        ball_radius: [m]. ball_mass: [kg].
        rim_height: Height of the rim above the object's top face, [m].
        rim_thickness: Thickness of the rim walls, [m].
    """

    ball_radius: float = 0.01
    ball_mass: float = 0.0105
    rim_height: float = 0.005
    rim_thickness: float = 0.003


@dataclass(frozen=True)
class CameraSpec:
    """The fixed camera of a case's videos (MuJoCo's free camera): it looks at
    ``lookat`` [m] from ``distance`` [m], turned ``azimuth`` [deg] about the vertical and
    ``elevation`` [deg] above the horizon (negative: looking down)."""

    lookat: tuple[float, ...] = (0.2, 0.1, 0.15)
    distance: float = 1.6
    azimuth: float = 120.0
    elevation: float = -50.0


#: Keys that change no result (what videos show): kept out of the content hash, so that
#: adding a camera to a case leaves its results, baseline rows and cache entries valid.
PRESENTATION_KEYS = ("camera",)


@dataclass(frozen=True)
class CaseSpec:
    """A whole case study."""

    id: str
    description: str
    demos: DemoSpec
    conveyor: ConveyorSpec = field(default_factory=ConveyorSpec)
    box: BoxSpec = field(default_factory=BoxSpec)
    obstacles: tuple[ObstacleSpec, ...] = ()
    test: TestSpec = field(default_factory=TestSpec)
    search: SearchSpec = field(default_factory=SearchSpec)
    robot_base: tuple[float, ...] = (0.0, 0.0, 0.0)
    object_half_size: float = 0.02
    object_mass: float = 0.1
    tracking_tolerance_m: float = 0.02
    payload: PayloadSpec | None = None
    camera: CameraSpec | None = None
    source: str = ""
    #: SHA-256 of the case's parsed content (canonical JSON of its TOML tables), so that
    #: comments and formatting do not change it; results record it.
    content_hash: str = ""
    #: A demonstrations file that replaces the simulated demonstrations (``--demos``;
    #: ``lfd_sim.bench.user_demos``), empty for the simulator's own. Not a TOML key.
    user_demos: str = ""
    #: For a case derived by difficulty axes (``CASE@axis=value``, :mod:`lfd_sim.task.axes`):
    #: the case it was derived from, and the axis values. Not TOML keys.
    base_id: str = ""
    axes: tuple[tuple[str, float], ...] = ()

    @property
    def seed_id(self) -> str:
        """The id a cell's seeds derive from: a derived case's base id, so that every level
        of an axis draws the same random numbers (common random numbers: a curve over
        levels compares like with like)."""
        return self.base_id or self.id


def demonstration_hash(case: CaseSpec) -> str:
    """SHA-256 of everything a case's demonstrations and fits depend on: the case without
    its test condition (where the test object starts, its jitter, the takt), its
    presentation and its names, plus the id its seeds derive from.

    The demonstrator, the scene and every learner read none of ``[test]``; only the test
    episode does. So the cells of ``CASE@offset=...`` and ``CASE@takt=...`` record the
    same demonstrations and fit the same models as ``CASE``'s, and share them
    (``tests/test_siblings.py`` checks it bit for bit).
    """
    kept = dataclasses.replace(
        case,
        id="",
        description="",
        test=TestSpec(),
        camera=None,
        source="",
        content_hash="",
        base_id="",
        axes=(),
    )
    parts: dict[str, object] = {"seed_id": case.seed_id, "case": repr(kept)}
    if case.demos.outliers:
        parts["outliers"] = case.demos.outliers
    if case.demos.on_alternative_route:
        parts["routes"] = [case.demos.routes, [list(p) for p in case.demos.alt_via]]
    text = json.dumps(parts)
    return hashlib.sha256(text.encode()).hexdigest()
