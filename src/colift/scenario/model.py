"""The immutable, validated :class:`Scenario`: a panel, its path, its robots and the
settings tables.

What the robots' kind owns (their specs, the path's poses, the panel's inertia) is
checked by that kind (:mod:`colift.robots.registry`); everything else here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from ..core.path import PanelPath
from ..core.payload import Payload
from ..errors import ScenarioError
from ..fields import check_keys, integer, number
from ..layout import RobotIndex
from ..robots.base import RobotKind
from ..robots.registry import kind_of, kind_of_robots
from .obstacles import check_obstacles
from .payloads import Uncertainty, payload_set
from .settings import LIMIT_KEYS, PLANNER_KEYS, FuzzyParams, Limits, Planner

__all__ = ["MAX_GRID_POINTS", "MIN_ROBOTS", "FuzzyParams", "Limits", "Planner", "Scenario"]

#: the fewest robots a scenario may have (any number above works)
MIN_ROBOTS = 2
#: the most grid points a plan may use (``[grid] points``, ``--grid``, ``with_grid``).
#: A plan's peak memory grows linearly with its grid, 15–39 kB per grid point on the
#: embedded scenarios; a plan that would exceed the memory budget is refused before
#: it starts (:mod:`colift.planning.resources`).
MAX_GRID_POINTS = 200_001


@dataclass(frozen=True)
class Scenario:
    """A validated, immutable scenario.

    Validated on construction, exactly like a TOML file: ``Scenario(...)`` and
    ``dataclasses.replace(sc, ...)`` raise the same :class:`ScenarioError` (same field,
    same message) as :func:`~colift.scenario.scenario_from_dict` would for the same
    values, and store canonical values (floats, tuples, each robot's defaults filled in).
    """

    name: str
    gravity: float
    grid_points: int
    mass: float
    #: the panel's inertia about its COM, as its kind reads it: a moment [kg·m²] about
    #: the normal of a panel moving in a plane, or the 3×3 matrix in panel axes (a
    #: tuple of rows)
    inertia: Any
    #: the panel path (the in-plane restriction for arms that move in a plane)
    path: PanelPath
    #: the robots' specs, all of one kind (:attr:`kind`)
    robots: tuple[Any, ...]
    limits: Limits = field(default_factory=Limits)
    planner: Planner = field(default_factory=Planner)
    fuzzy: FuzzyParams = field(default_factory=FuzzyParams)
    #: the COM in the panel frame [m] and the box size [m] (``None``: the box with the
    #: inertia's principal moments), for kinds whose panel has them
    com: tuple[float, ...] = (0.0, 0.0, 0.0)
    size: tuple[float, ...] | None = None
    #: the intervals of the panel's properties the plan must hold for (issue 19)
    uncertainty: Uncertainty | None = None
    #: explicit payloads the plan must hold too (tables from a file: a missing key takes
    #: the nominal value); stored as checked :class:`~colift.core.payload.Payload`
    cases: tuple[Any, ...] = ()
    #: the cell's fixed obstacles (:class:`~colift.core.shapes.Obstacle`, issue 21) and
    #: the height of its floor plane against gravity [m] (``None``: no floor)
    obstacles: tuple[Any, ...] = ()
    floor: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ScenarioError("name", f"expected a non-empty string, got {self.name!r}")
        put = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        put("gravity", number(self.gravity, "gravity", nonneg=True))
        put(
            "grid_points",
            integer(self.grid_points, "grid.points", minimum=3, maximum=MAX_GRID_POINTS),
        )
        put("mass", number(self.mass, "object.mass", positive=True))
        for name, cls in (("limits", Limits), ("planner", Planner), ("fuzzy", FuzzyParams)):
            if not isinstance(getattr(self, name), cls):
                raise ScenarioError(name, f"expected {cls.__name__}, got {getattr(self, name)!r}")
        kind = self._check_robots()
        for k, v in kind.check_cell(self).items():
            put(k, v)
        self._check_payloads(kind)
        put("obstacles", check_obstacles(self.obstacles, kind, self.robot_names))
        if self.floor is not None:
            put("floor", number(self.floor, "cell.floor"))
        self._check_contacts(kind)

    def _check_contacts(self, kind: RobotKind) -> None:
        """Every name in ``[planner] allowed_contacts`` names a body of the cell."""
        pairs = self.planner.allowed_contacts
        if not pairs:
            return
        bodies = kind.collision_world(self).bodies
        known = {b.name for b in bodies} | {b.link for b in bodies if b.link}
        for i, pair in enumerate(pairs):
            for name in pair:
                if name not in known:
                    raise ScenarioError(
                        f"planner.allowed_contacts[{i}]",
                        f"{name!r} names no body (robot.link, a link, panel, an obstacle "
                        f"or floor; e.g. {', '.join(sorted(known)[:4])})",
                    )

    def _check_payloads(self, kind: RobotKind) -> None:
        """Check and store the cases and the uncertainty; the whole set's size."""
        if not isinstance(self.cases, list | tuple):
            raise ScenarioError("object.cases", f"expected an array of tables, got {self.cases!r}")
        nominal = kind.nominal(self)
        cases = []
        for i, c in enumerate(self.cases):
            t = c.as_dict() if isinstance(c, Payload) else c
            if not isinstance(t, dict):
                raise ScenarioError(f"object.cases[{i}]", f"expected a table, got {c!r}")
            check_keys(t, f"object.cases[{i}]", {"mass", "com", "inertia"}, set())
            cases.append(
                kind.check_payload(
                    t.get("mass", nominal.mass),
                    t.get("com", nominal.com),
                    t.get("inertia", nominal.inertia),
                    f"object.cases[{i}]",
                )
            )
        object.__setattr__(self, "cases", tuple(cases))
        unc = self.uncertainty
        if unc is not None:
            if not isinstance(unc, Uncertainty):
                raise ScenarioError("object.uncertainty", f"expected a table, got {unc!r}")
            object.__setattr__(self, "uncertainty", unc.check(kind.com_axes))
        payload_set(nominal, self.cases, self.uncertainty)  # refuses too many

    def _check_robots(self) -> RobotKind:
        """Check and store the robots (at least :data:`MIN_ROBOTS`, of one kind, names
        unique); their kind."""
        robots = self.robots
        if not isinstance(robots, list | tuple):
            raise ScenarioError("robots", f"expected a sequence of robots, got {robots!r}")
        kind = kind_of_robots(robots)
        if len(robots) < MIN_ROBOTS:
            raise ScenarioError(
                "robots", f"at least {MIN_ROBOTS} robots are needed, got {len(robots)}"
            )
        checked = tuple(kind.check_robot(r, f"robots[{i}]") for i, r in enumerate(robots))
        names = [r.name for r in checked]
        if len(set(names)) != len(names):
            raise ScenarioError("robots.name", f"robot names must be unique, got {names!r}")
        object.__setattr__(self, "robots", checked)
        return kind

    def with_grid(self, points: int) -> Scenario:
        """A copy with another number of grid points (validated like the TOML)."""
        return replace(self, grid_points=points)

    def with_planner(self, **kwargs: Any) -> Scenario:
        """A copy with some ``[planner]`` fields replaced (validated like the TOML)."""
        check_keys(kwargs, "planner", set(PLANNER_KEYS), set())
        return replace(self, planner=replace(self.planner, **kwargs))

    def with_limits(self, **kwargs: float) -> Scenario:
        """A copy with some ``[limits]`` fields replaced."""
        check_keys(kwargs, "limits", set(LIMIT_KEYS), set())
        return replace(self, limits=replace(self.limits, **kwargs))

    def with_payload(self, mass: float, inertia: Any) -> Scenario:
        """A copy with another panel mass [kg] and inertia (as :attr:`inertia`; validated)."""
        return replace(self, mass=mass, inertia=inertia)

    def carrying(self, payload: Payload) -> Scenario:
        """A copy whose only panel is ``payload`` (its mass, COM and inertia; no
        uncertainty, no cases; validated): what a plan of the set shows that payload."""
        return replace(
            self,
            mass=payload.mass,
            com=tuple(payload.com),
            inertia=payload.inertia,
            uncertainty=None,
            cases=(),
        )

    @property
    def payloads(self) -> tuple[Payload, ...]:
        """Every panel the plan must hold, the nominal one first (issue 19)."""
        return payload_set(self.kind.nominal(self), self.cases, self.uncertainty)

    @property
    def robot_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.robots)

    @property
    def kind(self) -> RobotKind:
        """The robots' kind (:mod:`colift.robots.registry`)."""
        return kind_of(self.robots[0])

    @property
    def index(self) -> RobotIndex:
        """Joint offsets and wrench layout of the robots (``w`` from their kind)."""
        return self.kind.index(self.robots)
