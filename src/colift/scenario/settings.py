"""The settings tables of a scenario: ``[limits]``, ``[planner]`` and ``[fuzzy]``, each
an immutable dataclass validated on construction (same field, same message as the
TOML table would give).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from ..errors import ScenarioError
from ..fields import integer, number, shown

__all__ = [
    "DISCRETIZATIONS",
    "FUZZY_KEYS",
    "LIMIT_KEYS",
    "MAX_CHECK_SAMPLES",
    "MAX_PATH_SPEED",
    "MAX_REFINEMENTS",
    "PLANNER_KEYS",
    "FuzzyParams",
    "Limits",
    "Planner",
]

#: caps on the continuous-time check's settings (they multiply the plan's cost)
MAX_CHECK_SAMPLES = 64
MAX_REFINEMENTS = 20
#: ``[planner]`` speeds ``ṡ`` (cap, start, end) above this [1/s] are refused: the path
#: would take under 0.1 ms, and ``ṡ²`` beyond 1e8 loses the planner's tolerances
MAX_PATH_SPEED = 1e4
#: the values of ``[planner] discretization``
DISCRETIZATIONS = ("auto", "collocation", "interpolation")


@dataclass(frozen=True)
class Limits:
    """Optional panel-protection and gripper limits (``inf`` = none)."""

    internal_force: float = math.inf
    internal_moment: float = math.inf
    grasp_force: float = math.inf
    grasp_moment: float = math.inf

    def __post_init__(self) -> None:
        for f in fields(self):
            v = number(getattr(self, f.name), f"limits.{f.name}", nonneg=True, allow_inf=True)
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
        every row (besides both ends of the interval); 0 checks the ends only, and only
        with ``accept_unchecked``.
    accept_unchecked
        Allow ``check_samples = 0``; such a plan's status is ``"unchecked"``, never
        ``"ok"`` (issue 24 §1: the ends alone passed a 6.5 % excess inside the intervals
        of ``stretch``), and it is neither exported nor replayed.
    tolerance
        Relative excess of a limit between grid points that triggers refinement, and
        beyond which a plan is not ``ok``.
    clearance
        The smallest distance [m] every pair of bodies (arms, panel, obstacles, floor)
        must keep along the plan (issue 21); nearer is ``status = "collision"``.
    allowed_contacts
        Pairs of bodies that may touch, besides the defaults (each robot's links that
        hold the panel with the panel, adjacent links of one arm, a robot's base links
        with the floor): ``robot.link``, a link name (that link of every robot),
        ``panel``, an obstacle's name or ``floor``.
    collision_check
        Check the clearance along the plan (``--no-collision-check`` turns it off).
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
        number of facets, :func:`colift.topp.stages.choose_method`). Same profile.
    discretization
        Where a stage's rows hold: ``"collocation"`` (at its left grid point, toppra's
        default), ``"interpolation"`` (at both of its grid points, each with the
        stage's ``s̈``) or ``"auto"``: interpolation for ``optimal`` solved by
        elimination or, for a payload set, by cutting planes (its profile rides several
        rows at once, so collocation exceeds them at the interval ends: 0.3 % on
        ``paper``), collocation otherwise.
    smooth_ends
        ``s̈ = 0`` at both ends of the path (issue 20), so that ``q̈ = 0`` there and the
        torques start and end at the holding torques; the plan is then a smooth plan
        (:mod:`colift.planning.smooth`), as it is with any joint jerk or torque-rate limit.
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
    accept_unchecked: bool = False
    clearance: float = 0.01
    allowed_contacts: tuple[tuple[str, str], ...] = ()
    collision_check: bool = True
    smooth_ends: bool = False

    def __post_init__(self) -> None:
        for k, v in planner_values({f.name: getattr(self, f.name) for f in fields(self)}).items():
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
        tables (:mod:`colift.strategies.fuzzy_rules`), not the paper's.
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
        for k, v in fuzzy_values(given).items():
            object.__setattr__(self, k, v)


#: each table's keys, in the order the resolved scenario writes them
LIMIT_KEYS = tuple(f.name for f in fields(Limits))
PLANNER_KEYS = tuple(f.name for f in fields(Planner))
FUZZY_KEYS = tuple(f.name for f in fields(FuzzyParams))


def planner_values(t: dict[str, Any]) -> dict[str, Any]:
    """Validated, canonical ``[planner]`` values of ``t`` (missing ones: defaults)."""
    refine = t.get("refine", True)
    if not isinstance(refine, bool):
        raise ScenarioError("planner.refine", f"must be true or false, got {refine!r}")
    samples = integer(t.get("check_samples", 2), "planner.check_samples", minimum=0)
    if samples > MAX_CHECK_SAMPLES:
        raise ScenarioError(
            "planner.check_samples", f"at most {MAX_CHECK_SAMPLES} per interval, got {samples}"
        )
    unchecked = t.get("accept_unchecked", False)
    if not isinstance(unchecked, bool):
        raise ScenarioError("planner.accept_unchecked", f"must be true or false, got {unchecked!r}")
    if samples == 0 and not unchecked:
        raise ScenarioError(
            "planner.check_samples",
            "0 checks only the grid points and the interval ends (it passed a 6.5 % excess "
            "inside the intervals of stretch): at least 1, or set planner.accept_unchecked "
            "= true and the plan's status is 'unchecked'",
        )
    smooth = t.get("smooth_ends", False)
    if not isinstance(smooth, bool):
        raise ScenarioError("planner.smooth_ends", f"must be true or false, got {smooth!r}")
    rounds = integer(t.get("max_refinements", 8), "planner.max_refinements", minimum=0)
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
    collide = _contact_values(t)
    tol = number(t.get("tolerance", 1e-3), "planner.tolerance", nonneg=True)
    if tol > 0.5:
        raise ScenarioError("planner.tolerance", f"must be in [0, 0.5], got {tol!r}")
    speeds = {
        "start_speed": number(t.get("start_speed", 0.0), "planner.start_speed", nonneg=True),
        "end_speed": number(t.get("end_speed", 0.0), "planner.end_speed", nonneg=True),
        "mvc_cap": number(t.get("mvc_cap", 100.0), "planner.mvc_cap", positive=True),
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
        "accept_unchecked": unchecked,
        **collide,
        "smooth_ends": smooth,
    }


#: the largest ``[planner] clearance`` accepted [m]
MAX_CLEARANCE = 10.0


def _contact_values(t: dict[str, Any]) -> dict[str, Any]:
    """``clearance``, ``allowed_contacts`` and ``collision_check`` of ``t``, checked (the
    names in the pairs are checked against the cell's bodies by the scenario)."""
    clearance = number(t.get("clearance", 0.01), "planner.clearance", nonneg=True)
    if clearance > MAX_CLEARANCE:
        raise ScenarioError("planner.clearance", f"at most {MAX_CLEARANCE:g} m, got {clearance!r}")
    on = t.get("collision_check", True)
    if not isinstance(on, bool):
        raise ScenarioError("planner.collision_check", f"must be true or false, got {on!r}")
    raw = t.get("allowed_contacts", ())
    if not isinstance(raw, list | tuple):
        raise ScenarioError(
            "planner.allowed_contacts", f"expected a list of name pairs, got {shown(raw)!r}"
        )
    pairs = []
    for i, p in enumerate(raw):
        if (
            not isinstance(p, list | tuple)
            or len(p) != 2
            or not all(isinstance(n, str) and n for n in p)
        ):
            raise ScenarioError(
                f"planner.allowed_contacts[{i}]",
                f"expected a pair of names [a, b], got {shown(p)!r}",
            )
        pairs.append((p[0], p[1]))
    return {"clearance": clearance, "allowed_contacts": tuple(pairs), "collision_check": on}


def fuzzy_values(t: dict[str, Any]) -> dict[str, Any]:
    """Validated, canonical values of the ``[fuzzy]`` fields present in ``t``."""
    kw: dict[str, Any] = {}
    for key in ("position_scale", "e_scale", "de_scale", "zeta_scale"):
        if t.get(key) is not None:
            kw[key] = number(t[key], f"fuzzy.{key}", positive=True)
    for key in ("velocity_clip", "tol", "hold_margin"):
        if key in t:
            kw[key] = number(t[key], f"fuzzy.{key}", nonneg=True)
    if "hold_margin" in kw and kw["hold_margin"] >= 1:
        raise ScenarioError("fuzzy.hold_margin", f"must be below 1, got {kw['hold_margin']!r}")
    if "accumulate" in t:
        if t["accumulate"] not in ("sum", "last"):
            raise ScenarioError(
                "fuzzy.accumulate", f"must be 'sum' or 'last', got {t['accumulate']!r}"
            )
        kw["accumulate"] = t["accumulate"]
    if "max_iter" in t:
        kw["max_iter"] = integer(t["max_iter"], "fuzzy.max_iter", minimum=1)
    if "elements" in t:
        el = t["elements"]
        if (
            not isinstance(el, list | tuple)
            or not el
            or len(set(el)) != len(el)
            or any(isinstance(v, bool) or v not in (1, 2, 7, 8) for v in el)
        ):
            raise ScenarioError(
                "fuzzy.elements",
                "must be a non-empty list of distinct "
                f"elements drawn from [1, 7, 2, 8], got {shown(el)!r}",
            )
        kw["elements"] = tuple(int(v) for v in el)
    return kw
