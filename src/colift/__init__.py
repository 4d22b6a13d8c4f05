"""colift: time-optimal cooperative transport of a large panel by several manipulators.

Implements Cho & Kim, *Intelligent Load Distribution of Two Cooperating Robots for
Transporting of Large Flat Panel Displays*, with the corrections of design.md, and
goes beyond it with the exact optimum over internal forces.
"""

from __future__ import annotations

from .errors import (
    ColiftError,
    EliminationError,
    InfeasibleProblemError,
    KinematicsError,
    ResultFileError,
    ScenarioError,
    SingularPoseError,
    StrategyError,
    UnreachablePoseError,
)
from .planning.plan import plan
from .planning.result import PlanResult
from .problem.problem import Problem, build_problem
from .scenario import Scenario, load_scenario, scenario_from_dict
from .strategies import strategy_names
from .version import __version__

__all__ = [
    "ColiftError",
    "EliminationError",
    "InfeasibleProblemError",
    "KinematicsError",
    "PlanResult",
    "Problem",
    "ResultFileError",
    "Scenario",
    "ScenarioError",
    "SingularPoseError",
    "StrategyError",
    "UnreachablePoseError",
    "__version__",
    "build_problem",
    "load_scenario",
    "plan",
    "scenario_from_dict",
    "strategy_names",
]
