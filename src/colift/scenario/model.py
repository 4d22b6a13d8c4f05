"""Scenario files: schema, validation and the immutable :class:`Scenario`.

A scenario is a TOML file (schema in the README). :func:`load_scenario` accepts
the name of an embedded scenario (``"paper"``) or a path. Unknown fields are an
error, not a warning: a misspelt optional field would otherwise be silently
replaced by its default.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field, fields, replace
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from ..errors import ScenarioError
from ..layout import RobotIndex
from ..robots.base import RobotKind
from ..robots.registry import kind_of

if TYPE_CHECKING:
    from ..robots.spatial.path import SpatialPath
from ..robots.planar.spec import PanelPath, Robot
from ..robots.spatial.spec import _SPATIAL_ROBOT_KEYS, _SPATIAL_ROBOT_REQ, SpatialRobot

__all__ = [
    "EMBEDDED",
    "FuzzyParams",
    "MAX_GRID_POINTS",
    "MAX_TORQUE_LIMIT",
    "MIN_ROBOTS",
    "Limits",
    "Planner",
    "Scenario",
    "embedded_names",
    "load_scenario",
    "scenario_from_dict",
    "scenario_to_toml",
]

EMBEDDED = "colift.scenarios"
N_LINKS = 3
#: the fewest robots a scenario may have (any number above works)
MIN_ROBOTS = 2
#: caps on the continuous-time check's settings (they multiply the plan's cost)
MAX_CHECK_SAMPLES = 64
MAX_REFINEMENTS = 20
#: the most grid points a plan may use (``[grid] points``, ``--grid``, ``with_grid``).
#: A plan's peak memory grows linearly, about 11.7 kB per grid point with ``optimal``
#: and 6.5–6.7 kB with ``none`` and ``fuzzy`` (tracemalloc, paper, at 10 001 and
#: 40 001 points), plus 0.6–0.9 kB of result JSON per point: at the cap a plan
#: allocates about 2.3 GB and takes minutes, not hours.
MAX_GRID_POINTS = 200_001
#: the largest torque limit accepted [N·m]: far above any arm, and small enough that
#: the planner's normalised rows (τ/U) stay well inside floating-point range
MAX_TORQUE_LIMIT = 1e9
#: a path whose poses all lie within this of the first one does not move [m] / [rad]
MIN_PATH_MOVE = 1e-9
#: the largest finite joint velocity [rad/s] or acceleration [rad/s²] limit accepted
#: (beyond it, squares in the rows leave floating-point range; use inf for no limit)
MAX_RATE_LIMIT = 1e6


@dataclass(frozen=True)
class Limits:
    """Optional panel-protection and gripper limits (``inf`` = none)."""

    internal_force: float = math.inf
    internal_moment: float = math.inf
    grasp_force: float = math.inf
    grasp_moment: float = math.inf

    def __post_init__(self) -> None:
        for f in fields(self):
            v = _float(getattr(self, f.name), f"limits.{f.name}", nonneg=True, allow_inf=True)
            object.__setattr__(self, f.name, v)

    def as_dict(self) -> dict[str, float]:
        return {
            "internal_force": self.internal_force,
            "internal_moment": self.internal_moment,
            "grasp_force": self.grasp_force,
            "grasp_moment": self.grasp_moment,
        }


@dataclass(frozen=True)
class Planner:
    """Planner settings.

    Attributes
    ----------
    start_speed, end_speed
        Boundary ``ṡ`` [1/s].
    mvc_cap
        Cap on ``ṡ`` where nothing else bounds it [1/s].
    check_samples
        Points inside each grid interval at which the continuous-time check evaluates
        every row (besides both ends of the interval); 0 checks the ends only.
    tolerance
        Relative excess of a limit between grid points that triggers refinement, and
        beyond which a plan is not ``ok``.
    refine
        Insert grid points where the check finds an excess, and plan again.
    max_refinements
        Cap on the rounds of refinement.
    refine_method
        ``"insert"``: cut the offending intervals (a non-uniform grid); ``"tighten"``:
        keep the grid and scale the torque limits down where the check found an excess.
    optimal_method
        How strategy ``optimal`` solves its stage LPs with ``η`` free: ``"eliminate"``
        (zonotope facets), ``"lp"`` (``η`` as LP variables) or ``"auto"`` (by the
        number of facets, :func:`colift.stages.choose_method`). Same profile.
    discretization
        Where a stage's rows hold: ``"collocation"`` (at its left grid point, toppra's
        default), ``"interpolation"`` (at both of its grid points, each with the
        stage's ``s̈``) or ``"auto"``: interpolation for ``optimal`` solved by
        elimination (its profile rides several rows at once, so collocation exceeds
        them at the interval ends: 0.3 % on ``paper``), collocation otherwise.
    """

    start_speed: float = 0.0
    end_speed: float = 0.0
    mvc_cap: float = 100.0
    check_samples: int = 2
    tolerance: float = 1e-3
    refine: bool = True
    max_refinements: int = 8
    refine_method: str = "tighten"
    optimal_method: str = "auto"  # issue 10 §3
    discretization: str = "auto"

    def __post_init__(self) -> None:
        for k, v in _planner_values({f.name: getattr(self, f.name) for f in fields(self)}).items():
            object.__setattr__(self, k, v)


@dataclass(frozen=True)
class FuzzyParams:
    """The choices the paper leaves open (README, "Fuzzy parameters", justifies each).

    Attributes
    ----------
    position_scale
        ``P1y − P2y`` is divided by this [m]; ``None`` = the grasp separation
        ``|p1 − p2|`` (the largest altitude difference the panel can produce).
    e_scale
        ``e`` is divided by this [1/s]; ``None`` = the mean common MVC of ``none``.
    de_scale
        ``de/ds`` is divided by this [1/s per unit s]; ``None`` = ``e_scale`` (a change
        of one mean MVC along the whole path saturates).
    zeta_scale
        Output unit [N]; ``None`` = the panel's weight ``m g``.
    accumulate
        ``"sum"``: the velocity rule's ``Δζ`` adds up over iterations (error descent);
        ``"last"``: only the last iteration's ``Δζ`` is added to ``ζ_s``.
    velocity_clip
        ``|Σ Δζ| ≤ velocity_clip · zeta_scale``.
    tol
        Stop where ``|e| ≤ tol · e_scale``.
    max_iter
        Iteration cap of steps 7–12.
    elements
        The ζ elements driven, in the paper's numbering: 1 = f1x and 7 = f2x with the
        paper's Fig. 8 tables; 2 = f1y and 8 = f2y with colift's "vertical" variant
        tables (:mod:`colift.fuzzy_rules`), not the paper's.
    hold_margin
        Fraction of each torque limit kept free at rest (design.md §5).
    """

    position_scale: float | None = None
    e_scale: float | None = None
    de_scale: float | None = None
    zeta_scale: float | None = None
    accumulate: str = "sum"
    velocity_clip: float = 1.0
    tol: float = 0.02
    max_iter: int = 20
    elements: tuple[int, ...] = (1, 7)
    hold_margin: float = 0.1

    def __post_init__(self) -> None:
        given = {f.name: getattr(self, f.name) for f in fields(self)}
        given = {k: v for k, v in given.items() if v is not None}
        for k, v in _fuzzy_values(given).items():
            object.__setattr__(self, k, v)


@dataclass(frozen=True)
class Scenario:
    """A validated, immutable scenario.

    Validated on construction, exactly like a TOML file: ``Scenario(...)`` and
    ``dataclasses.replace(sc, ...)`` raise the same :class:`ScenarioError` (same field,
    same message) as :func:`scenario_from_dict` would for the same values, and store
    canonical values (floats, tuples, each robot's defaults filled in).
    """

    name: str
    gravity: float
    grid_points: int
    mass: float
    #: planar: the moment of inertia about the COM [kg·m²]; spatial: the 3×3 inertia
    #: about the COM in panel axes, as a tuple of rows
    inertia: Any
    #: a :class:`PanelPath` (planar) or a :class:`~colift.spatial.path.SpatialPath`
    #: (spatial: use :attr:`spatial_path`, typed)
    path: PanelPath
    #: :class:`Robot` (planar) or :class:`SpatialRobot` (spatial: use
    #: :attr:`spatial_robots`, typed)
    robots: tuple[Robot, ...]
    limits: Limits = field(default_factory=Limits)
    planner: Planner = field(default_factory=Planner)
    fuzzy: FuzzyParams = field(default_factory=FuzzyParams)
    #: spatial scenarios only: the COM in the panel frame [m] and the box size [m]
    #: (``None``: the box with the inertia's principal moments)
    com: tuple[float, ...] = (0.0, 0.0, 0.0)
    size: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ScenarioError("name", f"expected a non-empty string, got {self.name!r}")
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        put("gravity", _float(self.gravity, "gravity", nonneg=True))
        put(
            "grid_points",
            _int(self.grid_points, "grid.points", minimum=3, maximum=MAX_GRID_POINTS),
        )
        put("mass", _float(self.mass, "object.mass", positive=True))
        for name, cls in (("limits", Limits), ("planner", Planner), ("fuzzy", FuzzyParams)):
            if not isinstance(getattr(self, name), cls):
                raise ScenarioError(name, f"expected {cls.__name__}, got {getattr(self, name)!r}")
        robots = self.robots
        if isinstance(robots, list | tuple) and any(isinstance(r, SpatialRobot) for r in robots):
            self._spatial_post_init()
            return
        put("inertia", _float(self.inertia, "object.inertia", positive=True))
        if not isinstance(self.path, PanelPath):
            raise ScenarioError("path", f"expected a PanelPath, got {self.path!r}")
        raw: dict[str, Any] = {"kind": self.path.kind}
        wps = _as_lists(self.path.waypoints)
        if self.path.kind == "line" and len(wps) == 2:
            raw |= {"start": wps[0], "end": wps[1]}
        else:
            raw["waypoints"] = wps
        put("path", _path(raw))
        put("robots", _robots(self.robots))

    def _spatial_post_init(self) -> None:
        """Validation of a spatial scenario (design.md §8)."""
        from ..robots.spatial.panel import PanelSpec
        from ..robots.spatial.path import SpatialPath

        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        robots = self.robots
        if not all(isinstance(r, SpatialRobot) for r in robots):
            raise ScenarioError(
                "robots",
                "mixing planar (link_lengths) and spatial (model/urdf) robots in one "
                "scenario is not supported",
            )
        if len(robots) < MIN_ROBOTS:
            raise ScenarioError(
                "robots", f"at least {MIN_ROBOTS} robots are needed, got {len(robots)}"
            )
        names = [r.name for r in robots]
        if len(set(names)) != len(names):
            raise ScenarioError("robots.name", f"robot names must be unique, got {names!r}")
        put("robots", tuple(robots))
        if not isinstance(self.path, SpatialPath):
            raise ScenarioError(
                "path", f"expected a spatial path ({{xyz, rpy}} poses), got {self.path!r}"
            )
        panel = PanelSpec(mass=self.mass, com=self.com, inertia=self.inertia, size=self.size)
        put("com", tuple(float(v) for v in panel.com))
        put("inertia", tuple(tuple(float(v) for v in row) for row in panel.inertia))
        put("size", None if panel.size is None else tuple(float(v) for v in panel.size))

    def with_grid(self, points: int) -> Scenario:
        """A copy with another number of grid points (validated like the TOML)."""
        return replace(self, grid_points=points)

    def with_planner(self, **kwargs: Any) -> Scenario:
        """A copy with some ``[planner]`` fields replaced (validated like the TOML)."""
        unknown = sorted(set(kwargs) - {f.name for f in fields(Planner)})
        if unknown:
            _check_keys(kwargs, "planner", {f.name for f in fields(Planner)}, set())
        return replace(self, planner=replace(self.planner, **kwargs))

    def with_limits(self, **kwargs: float) -> Scenario:
        """A copy with some ``[limits]`` fields replaced."""
        merged = self.limits.as_dict() | kwargs
        return replace(self, limits=_limits(merged, "limits"))

    def with_payload(self, mass: float, inertia: float) -> Scenario:
        """A copy with another panel mass [kg] and inertia [kg·m²] (validated)."""
        return replace(self, mass=mass, inertia=inertia)

    @property
    def robot_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.robots)

    @property
    def spatial(self) -> bool:
        """Whether the robots are spatial (URDF) arms (design.md §8)."""
        return isinstance(self.robots[0], SpatialRobot)

    @property
    def spatial_robots(self) -> tuple[SpatialRobot, ...]:
        """The robots of a spatial scenario (typed); raises for a planar one."""
        if not self.spatial:
            raise ScenarioError("robots", "expected spatial (URDF) robots")
        return cast("tuple[SpatialRobot, ...]", self.robots)

    @property
    def planar_robots(self) -> tuple[Robot, ...]:
        """The robots of a planar scenario (typed); raises for a spatial one."""
        if self.spatial:
            raise ScenarioError("robots", "expected planar robots")
        return cast("tuple[Robot, ...]", self.robots)

    @property
    def spatial_path(self) -> SpatialPath:
        """The panel path of a spatial scenario (typed)."""
        if not self.spatial:
            raise ScenarioError("path", "expected a spatial path")
        return cast("SpatialPath", self.path)

    @property
    def panel(self) -> Any:
        """The panel's :class:`~colift.spatial.panel.PanelSpec` (spatial scenarios)."""
        from ..robots.spatial.panel import PanelSpec

        if not self.spatial:
            raise ScenarioError(
                "object", "the panel's 3-D mass properties exist only for spatial scenarios"
            )
        return PanelSpec(mass=self.mass, com=self.com, inertia=self.inertia, size=self.size)

    @property
    def kind(self) -> RobotKind:
        """The robots' kind (:mod:`colift.robots.registry`)."""
        return kind_of(self.robots[0])

    @property
    def index(self) -> RobotIndex:
        """Joint offsets and wrench layout of the robots (``w`` from their kind)."""
        return self.kind.index(self.robots)


# ---------------------------------------------------------------- validation helpers


def _float(
    value: Any, name: str, *, positive: bool = False, nonneg: bool = False, allow_inf: bool = False
) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ScenarioError(name, f"expected a number, got {value!r}")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not allow_inf):
        raise ScenarioError(name, f"must be finite, got {value!r}")
    if positive and not v > 0:
        raise ScenarioError(name, f"must be positive, got {value!r}")
    if nonneg and v < 0:
        raise ScenarioError(name, f"must not be negative, got {value!r}")
    return v


def _int(value: Any, name: str, *, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ScenarioError(name, f"expected an integer, got {value!r}")
    if value < minimum:
        raise ScenarioError(name, f"must be at least {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ScenarioError(name, f"must be at most {maximum}, got {value!r}")
    return value


def _vector(value: Any, name: str, length: int, **kw: bool) -> tuple[float, ...]:
    if not isinstance(value, list | tuple):
        raise ScenarioError(name, f"expected a list of {length} numbers, got {value!r}")
    if len(value) != length:
        raise ScenarioError(name, f"expected {length} values, got {len(value)}: {value!r}")
    return tuple(_float(v, f"{name}[{i}]", **kw) for i, v in enumerate(value))


def _table(value: Any, name: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ScenarioError(name, f"expected a table, got {value!r}")
    return value


def _check_keys(table: dict[str, Any], name: str, allowed: set[str], required: set[str]) -> None:
    prefix = f"{name}." if name else ""
    for key in table:
        if key not in allowed:
            raise ScenarioError(
                f"{prefix}{key}", f"unknown field (allowed: {', '.join(sorted(allowed))})"
            )
    for key in sorted(required):
        if key not in table:
            raise ScenarioError(f"{prefix}{key}", "missing required field")


_TOP = {"name", "gravity", "grid", "object", "path", "robots", "limits", "planner", "fuzzy"}
_ROBOT_REQ = {
    "name",
    "base",
    "link_lengths",
    "link_masses",
    "torque_limits",
    "grasp",
    "grasp_angle",
    "elbow",
}
_ROBOT_OPT = {"link_com", "link_inertia", "friction", "velocity_limits", "acceleration_limits"}
_LIMITS = set(Limits().as_dict())


#: robot names become joint labels, CSV columns, MuJoCo element names and TOML keys:
#: letters, digits, ``_`` and ``-`` only, starting with a letter
ROBOT_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}")


def _robot_name(value: Any, field: str) -> None:
    if not isinstance(value, str) or not ROBOT_NAME.fullmatch(value):
        raise ScenarioError(
            field,
            "expected a name of letters, digits, '_' and '-' that starts with a letter "
            f"(at most 64 characters), got {value!r}",
        )


def _robot(raw: Any, name: str) -> Robot:
    t = _table(raw, name)
    _check_keys(t, name, _ROBOT_REQ | _ROBOT_OPT, _ROBOT_REQ)
    _robot_name(t["name"], f"{name}.name")
    lengths = _vector(t["link_lengths"], f"{name}.link_lengths", N_LINKS, positive=True)
    masses = _vector(t["link_masses"], f"{name}.link_masses", N_LINKS, positive=True)
    if "link_com" in t:
        com = _vector(t["link_com"], f"{name}.link_com", N_LINKS)
    else:
        com = tuple(0.5 * L for L in lengths)
    if "link_inertia" in t:
        inertia = _vector(t["link_inertia"], f"{name}.link_inertia", N_LINKS, positive=True)
    else:
        inertia = tuple(m * L * L / 12.0 for m, L in zip(masses, lengths, strict=True))
    friction = (
        _vector(t["friction"], f"{name}.friction", N_LINKS, nonneg=True)
        if "friction" in t
        else (0.0,) * N_LINKS
    )
    elbow = t["elbow"]
    if isinstance(elbow, bool) or elbow not in (1, -1):
        raise ScenarioError(f"{name}.elbow", f"must be 1 or -1, got {elbow!r}")
    base = _vector(t["base"], f"{name}.base", 2)
    grasp = _vector(t["grasp"], f"{name}.grasp", 2)
    return Robot(
        name=t["name"],
        base=(base[0], base[1]),
        link_lengths=lengths,
        link_masses=masses,
        link_com=com,
        link_inertia=inertia,
        torque_limits=_torque_limits(t["torque_limits"], f"{name}.torque_limits"),
        friction=friction,
        grasp=(grasp[0], grasp[1]),
        grasp_angle=_float(t["grasp_angle"], f"{name}.grasp_angle"),
        elbow=int(elbow),
        velocity_limits=_rate_limits(t.get("velocity_limits"), f"{name}.velocity_limits"),
        acceleration_limits=_rate_limits(
            t.get("acceleration_limits"), f"{name}.acceleration_limits"
        ),
    )


def _rate_limits(value: Any, name: str) -> tuple[float, ...] | None:
    """Joint velocity or acceleration limits: positive, ``inf`` for an unlimited joint;
    ``None`` (absent, or every joint unlimited) means no rows at all."""
    if value is None:
        return None
    lims = _vector(value, name, N_LINKS, positive=True, allow_inf=True)
    cap = MAX_RATE_LIMIT
    for i, v in enumerate(lims):
        if math.isfinite(v) and v > cap:
            raise ScenarioError(
                f"{name}[{i}]", f"must be at most {cap:g} (or inf for no limit), got {value[i]!r}"
            )
    return None if all(math.isinf(v) for v in lims) else lims


def _torque_limits(value: Any, name: str) -> tuple[float, ...]:
    lims = _vector(value, name, N_LINKS, positive=True)
    for i, v in enumerate(lims):
        if v > MAX_TORQUE_LIMIT:
            raise ScenarioError(
                f"{name}[{i}]", f"must be at most {MAX_TORQUE_LIMIT:g} N·m, got {value[i]!r}"
            )
    return lims


def _path(raw: Any) -> PanelPath:
    t = _table(raw, "path")
    kind = t.get("kind")
    pts: tuple[tuple[float, ...], ...]
    if kind == "line":
        _check_keys(t, "path", {"kind", "start", "end"}, {"kind", "start", "end"})
        pts = (_vector(t["start"], "path.start", 3), _vector(t["end"], "path.end", 3))
    elif kind == "spline":
        _check_keys(t, "path", {"kind", "waypoints"}, {"kind", "waypoints"})
        wps = t["waypoints"]
        if not isinstance(wps, list) or len(wps) < 2:
            raise ScenarioError("path.waypoints", f"expected at least 2 waypoints, got {wps!r}")
        pts = tuple(_vector(w, f"path.waypoints[{i}]", 3) for i, w in enumerate(wps))
    else:
        raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {kind!r}")
    move = max(abs(a - b) for p in pts[1:] for a, b in zip(p, pts[0], strict=True))
    if not move > MIN_PATH_MOVE:
        what = "start and end are" if kind == "line" else "all waypoints are"
        raise ScenarioError(
            "path",
            f"{what} the same pose {pts[0]!r} (they must differ by more than "
            f"{MIN_PATH_MOVE:g} m or rad): a path must move",
        )
    return PanelPath(kind=kind, waypoints=tuple((p[0], p[1], p[2]) for p in pts))


def _limits(raw: Any, name: str) -> Limits:
    t = _table(raw, name)
    _check_keys(t, name, _LIMITS, set())
    return Limits(
        **{k: _float(v, f"{name}.{k}", nonneg=True, allow_inf=True) for k, v in t.items()}
    )


#: ``[planner]`` speeds ``ṡ`` (cap, start, end) above this [1/s] are refused: the path
#: would take under 0.1 ms, and ``ṡ²`` beyond 1e8 loses the planner's tolerances
MAX_PATH_SPEED = 1e4
#: the values of ``[planner] discretization``
DISCRETIZATIONS = ("auto", "collocation", "interpolation")

#: the ``[planner]`` keys, in the order the resolved scenario writes them
_PLANNER_KEYS = tuple(f.name for f in fields(Planner))


def _planner_values(t: dict[str, Any]) -> dict[str, Any]:
    """Validated, canonical ``[planner]`` values of ``t`` (missing ones: defaults)."""
    refine = t.get("refine", True)
    if not isinstance(refine, bool):
        raise ScenarioError("planner.refine", f"must be true or false, got {refine!r}")
    samples = _int(t.get("check_samples", 2), "planner.check_samples", minimum=0)
    if samples > MAX_CHECK_SAMPLES:
        raise ScenarioError(
            "planner.check_samples", f"at most {MAX_CHECK_SAMPLES} per interval, got {samples}"
        )
    rounds = _int(t.get("max_refinements", 8), "planner.max_refinements", minimum=0)
    if rounds > MAX_REFINEMENTS:
        raise ScenarioError("planner.max_refinements", f"at most {MAX_REFINEMENTS}, got {rounds}")
    method = t.get("refine_method", "tighten")
    if method not in ("insert", "tighten"):
        raise ScenarioError(
            "planner.refine_method", f"must be 'insert' or 'tighten', got {method!r}"
        )
    optimal_method = t.get("optimal_method", "auto")
    if optimal_method not in ("auto", "eliminate", "lp"):
        raise ScenarioError(
            "planner.optimal_method",
            f"must be 'auto', 'eliminate' or 'lp', got {optimal_method!r}",
        )
    discretization = t.get("discretization", "auto")
    if discretization not in DISCRETIZATIONS:
        raise ScenarioError(
            "planner.discretization",
            f"must be 'auto', 'collocation' or 'interpolation', got {discretization!r}",
        )
    tol = _float(t.get("tolerance", 1e-3), "planner.tolerance", nonneg=True)
    if tol > 0.5:
        raise ScenarioError("planner.tolerance", f"must be in [0, 0.5], got {tol!r}")
    speeds = {
        "start_speed": _float(t.get("start_speed", 0.0), "planner.start_speed", nonneg=True),
        "end_speed": _float(t.get("end_speed", 0.0), "planner.end_speed", nonneg=True),
        "mvc_cap": _float(t.get("mvc_cap", 100.0), "planner.mvc_cap", positive=True),
    }
    for key, v in speeds.items():
        if v > MAX_PATH_SPEED:
            raise ScenarioError(
                f"planner.{key}", f"at most {MAX_PATH_SPEED:g} 1/s (the path in 0.1 ms), got {v!r}"
            )
    return {
        **speeds,
        "check_samples": samples,
        "tolerance": tol,
        "refine": refine,
        "max_refinements": rounds,
        "refine_method": method,
        "optimal_method": optimal_method,
        "discretization": discretization,
    }


def _planner(raw: Any) -> Planner:
    t = _table(raw, "planner")
    _check_keys(t, "planner", set(_PLANNER_KEYS), set())
    return Planner(**t)


def _fuzzy_values(t: dict[str, Any]) -> dict[str, Any]:
    """Validated, canonical values of the ``[fuzzy]`` fields present in ``t``."""
    kw: dict[str, Any] = {}
    for key in ("position_scale", "e_scale", "de_scale", "zeta_scale"):
        if t.get(key) is not None:
            kw[key] = _float(t[key], f"fuzzy.{key}", positive=True)
    for key in ("velocity_clip", "tol", "hold_margin"):
        if key in t:
            kw[key] = _float(t[key], f"fuzzy.{key}", nonneg=True)
    if "hold_margin" in kw and kw["hold_margin"] >= 1:
        raise ScenarioError("fuzzy.hold_margin", f"must be below 1, got {kw['hold_margin']!r}")
    if "accumulate" in t:
        if t["accumulate"] not in ("sum", "last"):
            raise ScenarioError(
                "fuzzy.accumulate", f"must be 'sum' or 'last', got {t['accumulate']!r}"
            )
        kw["accumulate"] = t["accumulate"]
    if "max_iter" in t:
        kw["max_iter"] = _int(t["max_iter"], "fuzzy.max_iter", minimum=1)
    if "elements" in t:
        el = t["elements"]
        shown = list(el) if isinstance(el, tuple) else el
        if (
            not isinstance(el, list | tuple)
            or not el
            or len(set(el)) != len(el)
            or any(isinstance(v, bool) or v not in (1, 2, 7, 8) for v in el)
        ):
            raise ScenarioError(
                "fuzzy.elements",
                "must be a non-empty list of distinct "
                f"elements drawn from [1, 7, 2, 8], got {shown!r}",
            )
        kw["elements"] = tuple(int(v) for v in el)
    return kw


def _fuzzy(raw: Any) -> FuzzyParams:
    t = _table(raw, "fuzzy")
    allowed = {f.name for f in fields(FuzzyParams)}
    _check_keys(t, "fuzzy", allowed, set())
    return FuzzyParams(**t)


def _as_lists(v: Any) -> Any:
    return [_as_lists(x) for x in v] if isinstance(v, tuple) else v


def _robots(robots: Any) -> tuple[Robot, ...]:
    """Every robot validated like a ``[[robots]]`` table; at least two, names unique."""
    if not isinstance(robots, list | tuple):
        raise ScenarioError("robots", f"expected a sequence of robots, got {robots!r}")
    if len(robots) < MIN_ROBOTS:
        raise ScenarioError("robots", f"at least {MIN_ROBOTS} robots are needed, got {len(robots)}")
    out = []
    for i, r in enumerate(robots):
        if not isinstance(r, Robot):
            raise ScenarioError(f"robots[{i}]", f"expected a Robot, got {r!r}")
        # lists, as TOML gives them: the messages are then those of a file, value for value
        raw = {f.name: _as_lists(getattr(r, f.name)) for f in fields(Robot)}
        out.append(_robot(raw, f"robots[{i}]"))
    names = [r.name for r in out]
    if len(set(names)) != len(names):
        raise ScenarioError("robots.name", f"robot names must be unique, got {names!r}")
    return tuple(out)


def _is_spatial_table(r: Any) -> bool:
    return isinstance(r, dict) and ("model" in r or "urdf" in r)


def _spatial_robot(raw: Any, name: str, base_dir: Path | None) -> SpatialRobot:
    t = _table(raw, name)
    _check_keys(t, name, _SPATIAL_ROBOT_KEYS, _SPATIAL_ROBOT_REQ)
    rname = t["name"]
    _robot_name(rname, f"{name}.name")
    label = f"robots[{rname!r}]"
    for key in ("model", "urdf", "tool_frame"):
        if key in t and not isinstance(t[key], str):
            raise ScenarioError(f"{label}.{key}", f"expected a string, got {t[key]!r}")
    urdf = t.get("urdf")
    if urdf is not None:
        p = Path(urdf).expanduser()
        if not p.is_absolute():
            p = (base_dir or Path.cwd()) / p
        urdf = str(p.resolve())

    def pose(key: str) -> tuple[Any, Any]:
        v = t[key]
        if not isinstance(v, dict) or set(v) != {"xyz", "rpy"}:
            raise ScenarioError(f"{label}.{key}", f"expected {{xyz = [..], rpy = [..]}}, got {v!r}")
        return v["xyz"], v["rpy"]

    lj = t.get("locked_joints", {})
    if isinstance(lj, dict):
        locked = tuple((str(k), v) for k, v in lj.items())
    elif isinstance(lj, list) and all(isinstance(k, str) for k in lj):
        locked = tuple((k, 0.0) for k in lj)
    else:
        raise ScenarioError(
            f"{label}.locked_joints", f"expected a table {{joint = value}}, got {lj!r}"
        )
    for jn, v in locked:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ScenarioError(f"{label}.locked_joints.{jn}", f"expected a number, got {v!r}")
    q0 = t["q_init"]
    if not isinstance(q0, list) or not all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in q0
    ):
        raise ScenarioError(f"{label}.q_init", f"expected a list of numbers, got {q0!r}")
    for key in ("torque_limits", "velocity_limits", "acceleration_limits", "friction"):
        v = t.get(key)
        if v is not None and not (
            isinstance(v, list)
            and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
        ):
            raise ScenarioError(f"{label}.{key}", f"expected a list of numbers, got {v!r}")
    (bx, br), (gx, gr) = pose("base"), pose("grasp")
    return SpatialRobot(
        name=rname,
        model=t.get("model"),
        urdf=urdf,
        tool_frame=t["tool_frame"],
        base_xyz=bx,
        base_rpy=br,
        grasp_xyz=gx,
        grasp_rpy=gr,
        q_init=tuple(q0),
        locked_joints=locked,
        torque_limits=t.get("torque_limits"),
        velocity_limits=t.get("velocity_limits"),
        acceleration_limits=t.get("acceleration_limits"),
        friction=t.get("friction"),
    )


def _spatial_path(raw: Any) -> Any:
    from ..robots.spatial.path import SpatialPath

    t = _table(raw, "path")
    kind = t.get("kind")
    if kind == "line":
        _check_keys(t, "path", {"kind", "start", "end"}, {"kind", "start", "end"})
        wps = [t["start"], t["end"]]
    elif kind == "spline":
        _check_keys(t, "path", {"kind", "waypoints"}, {"kind", "waypoints"})
        wps = t["waypoints"]
        if not isinstance(wps, list) or len(wps) < 2:
            raise ScenarioError("path.waypoints", f"expected at least 2 waypoints, got {wps!r}")
    else:
        raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {kind!r}")
    return SpatialPath.from_waypoints(kind, wps)


def _spatial_scenario(
    data: dict[str, Any], name: str, grid: dict[str, Any], base_dir: Path | None
) -> Scenario:
    obj = _table(data["object"], "object")
    _check_keys(obj, "object", {"mass", "com", "inertia", "size"}, {"mass", "inertia"})
    robots_raw = data["robots"]
    robots = tuple(_spatial_robot(r, f"robots[{i}]", base_dir) for i, r in enumerate(robots_raw))
    return Scenario(
        name=name,
        gravity=_float(data.get("gravity", 9.81), "gravity", nonneg=True),
        grid_points=_int(
            grid.get("points", 1001), "grid.points", minimum=3, maximum=MAX_GRID_POINTS
        ),
        mass=_float(obj["mass"], "object.mass", positive=True),
        inertia=obj["inertia"],
        com=obj.get("com", (0.0, 0.0, 0.0)),
        size=obj.get("size"),
        path=_spatial_path(data["path"]),
        robots=cast("tuple[Robot, ...]", robots),  # spatial: Scenario.spatial_robots
        limits=_limits(data.get("limits", {}), "limits"),
        planner=_planner(data.get("planner", {})),
        fuzzy=_fuzzy(data.get("fuzzy", {})),
    )


def scenario_from_dict(
    data: dict[str, Any], default_name: str = "scenario", base_dir: str | Path | None = None
) -> Scenario:
    """Validate a parsed TOML document into a :class:`Scenario`.

    A scenario is spatial when its robots give ``model`` or ``urdf`` (design.md §8);
    a relative ``urdf`` is read from ``base_dir`` (the scenario file's directory;
    default: the current directory) and stored absolute.

    Raises
    ------
    ScenarioError
        Naming the first offending field and its value.
    """
    data = _table(data, "scenario")
    _check_keys(data, "", _TOP, {"object", "path", "robots"})
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise ScenarioError("name", f"expected a non-empty string, got {name!r}")
    grid = _table(data.get("grid", {}), "grid")
    _check_keys(grid, "grid", {"points"}, set())
    rr = data["robots"]
    if isinstance(rr, list) and any(_is_spatial_table(r) for r in rr):
        if not all(_is_spatial_table(r) for r in rr):
            planar = [i for i, r in enumerate(rr) if not _is_spatial_table(r)]
            raise ScenarioError(
                f"robots[{planar[0]}]",
                "mixing planar (link_lengths) and spatial (model/urdf) robots in one scenario "
                "is not supported: give every robot a model or urdf, or none",
            )
        if len(rr) < MIN_ROBOTS:
            raise ScenarioError("robots", f"at least {MIN_ROBOTS} robots are needed, got {len(rr)}")
        return _spatial_scenario(data, name, grid, None if base_dir is None else Path(base_dir))
    obj = _table(data["object"], "object")
    _check_keys(obj, "object", {"mass", "inertia"}, {"mass", "inertia"})
    robots_raw = data["robots"]
    if not isinstance(robots_raw, list):
        raise ScenarioError("robots", f"expected an array of tables, got {robots_raw!r}")
    if len(robots_raw) < MIN_ROBOTS:
        raise ScenarioError(
            "robots", f"at least {MIN_ROBOTS} robots are needed, got {len(robots_raw)}"
        )
    robots = tuple(_robot(r, f"robots[{i}]") for i, r in enumerate(robots_raw))
    return Scenario(
        name=name,
        gravity=_float(data.get("gravity", 9.81), "gravity", nonneg=True),
        grid_points=_int(
            grid.get("points", 1001), "grid.points", minimum=3, maximum=MAX_GRID_POINTS
        ),
        mass=_float(obj["mass"], "object.mass", positive=True),
        inertia=_float(obj["inertia"], "object.inertia", positive=True),
        path=_path(data["path"]),
        robots=robots,
        limits=_limits(data.get("limits", {}), "limits"),
        planner=_planner(data.get("planner", {})),
        fuzzy=_fuzzy(data.get("fuzzy", {})),
    )


def embedded_names() -> list[str]:
    """Names of the scenarios shipped inside the package."""
    root = resources.files(EMBEDDED)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def load_scenario(source: str | Path) -> Scenario:
    """Load an embedded scenario by name (``"paper"``) or a TOML file by path."""
    text: str
    src = str(source)
    base_dir: Path | None = None
    if not src.endswith(".toml") and src in embedded_names():
        text = resources.files(EMBEDDED).joinpath(f"{src}.toml").read_text(encoding="utf-8")
        default_name = src
    else:
        p = Path(src)
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            hint = f" (embedded scenarios: {', '.join(embedded_names())})"
            raise ScenarioError("scenario", f"cannot read {src!r}: {exc}{hint}") from None
        default_name = p.stem
        base_dir = p.resolve().parent
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError("scenario", f"{src!r} is not valid TOML: {exc}") from None
    return scenario_from_dict(data, default_name=default_name, base_dir=base_dir)


# ---------------------------------------------------------------- TOML output


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")


def _toml_key(k: str) -> str:
    return k if k and all(c.isalnum() or c in "_-" for c in k) else _toml_value(k)


def _pose_toml(xyz: Any, rpy: Any) -> str:
    xyz, rpy = [float(v) for v in xyz], [float(v) for v in rpy]
    return f"{{ xyz = {_toml_value(xyz)}, rpy = {_toml_value(rpy)} }}"


def scenario_to_toml(sc: Scenario) -> str:
    """The resolved scenario, every default filled in, as TOML text.

    Spatial robots are written with their resolved limits and an absolute ``urdf``
    (or their ``model``), so the text reads back the same from any directory.
    """
    lines = [f"name = {_toml_value(sc.name)}", f"gravity = {_toml_value(sc.gravity)}", ""]
    lines += ["[grid]", f"points = {sc.grid_points}", ""]
    if sc.spatial:
        lines += [
            "[object]",
            f"mass = {_toml_value(sc.mass)}",
            f"com = {_toml_value(list(sc.com))}",
            f"inertia = {_toml_value([list(r) for r in sc.inertia])}",
        ]
        if sc.size is not None:
            lines.append(f"size = {_toml_value(list(sc.size))}")
        lines += ["", "[path]", f"kind = {_toml_value(sc.path.kind)}"]
        sp = sc.spatial_path
        poses = [_pose_toml(x, r) for x, r in zip(sp.xyz, sp.rpy, strict=True)]
        if sc.path.kind == "line":
            lines += [f"start = {poses[0]}", f"end = {poses[1]}"]
        else:
            lines += ["waypoints = [", *(f"  {p}," for p in poses), "]"]
    else:
        lines += [
            "[object]",
            f"mass = {_toml_value(sc.mass)}",
            f"inertia = {_toml_value(sc.inertia)}",
        ]
        lines += ["", "[path]", f"kind = {_toml_value(sc.path.kind)}"]
    if not sc.spatial:
        pp = cast(PanelPath, sc.path)
        if pp.kind == "line":
            lines += [
                f"start = {_toml_value(pp.waypoints[0])}",
                f"end = {_toml_value(pp.waypoints[1])}",
            ]
        else:
            lines += ["waypoints = " + _toml_value(pp.waypoints)]
    lines += ["", "[planner]"]
    lines += [f"{k} = {_toml_value(getattr(sc.planner, k))}" for k in _PLANNER_KEYS]
    lines += ["", "[limits]"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in sc.limits.as_dict().items()]
    lines += ["", "[fuzzy]  # unset scales are derived from the scenario (README)"]
    for f in fields(FuzzyParams):
        v = getattr(sc.fuzzy, f.name)
        if v is not None:
            lines.append(f"{f.name} = {_toml_value(list(v) if isinstance(v, tuple) else v)}")
    if sc.spatial:
        for r in sc.spatial_robots:
            lines += ["", "[[robots]]", f"name = {_toml_value(r.name)}"]
            if r.model is not None:
                lines.append(f"model = {_toml_value(r.model)}")
            else:
                lines.append(f"urdf = {_toml_value(r.urdf)}")
            lines += [
                f"tool_frame = {_toml_value(r.tool_frame)}",
                f"base = {_pose_toml(r.base_xyz, r.base_rpy)}",
                f"grasp = {_pose_toml(r.grasp_xyz, r.grasp_rpy)}",
                f"q_init = {_toml_value(list(r.q_init))}",
            ]
            if r.locked_joints:
                inner = ", ".join(f"{_toml_key(k)} = {_toml_value(v)}" for k, v in r.locked_joints)
                lines.append(f"locked_joints = {{ {inner} }}")
            for k in ("torque_limits", "velocity_limits", "acceleration_limits", "friction"):
                if getattr(r, k) is not None:
                    lines.append(f"{k} = {_toml_value(list(getattr(r, k)))}")
        return "\n".join(lines) + "\n"
    for rp in sc.planar_robots:
        lines += ["", "[[robots]]"]
        for k in (
            "name",
            "base",
            "link_lengths",
            "link_masses",
            "link_com",
            "link_inertia",
            "torque_limits",
            "friction",
            "grasp",
            "grasp_angle",
            "elbow",
            "velocity_limits",
            "acceleration_limits",
        ):
            if getattr(rp, k) is not None:
                lines.append(f"{k} = {_toml_value(getattr(rp, k))}")
    return "\n".join(lines) + "\n"
