"""Shared fixtures. Oracles (toppra, cvxpy, scikit-fuzzy) are imported only in tests."""

from __future__ import annotations

import copy
import os
import sys
import tomllib
from importlib import resources
from typing import Any

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

from colift import load_scenario, scenario_from_dict
from colift.problem.problem import build_problem

settings.register_profile(
    "colift", deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
settings.load_profile("colift")


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every pyplot figure a test left open (more than 20 open figures warn, and
    each holds its canvas in memory); a no-op where pyplot was never imported."""
    yield
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def paper_dict() -> dict[str, Any]:
    text = resources.files("colift.scenarios").joinpath("paper.toml").read_text()
    return tomllib.loads(text)


def variant(**changes: Any) -> dict[str, Any]:
    """A deep copy of the paper scenario with dotted-path changes, e.g. ``{"object.mass": 5}``."""
    d = copy.deepcopy(paper_dict())
    for key, value in changes.items():
        node: Any = d
        parts = key.replace("]", "").replace("[", ".").split(".")
        for p in parts[:-1]:
            node = node[int(p)] if p.isdigit() else node.setdefault(p, {})
        last = parts[-1]
        if value is DELETE:
            del node[int(last) if last.isdigit() else last]
        elif last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value
    return d


DELETE = object()


@pytest.fixture(scope="session")
def paper():
    return load_scenario("paper")


@pytest.fixture(scope="session")
def paper_problem(paper):
    return build_problem(paper)


@pytest.fixture(scope="session")
def spline_scenario():
    d = variant()
    d["name"] = "spline-s"
    d["path"] = {
        "kind": "spline",
        "waypoints": [[1.2, 1.2, 0.0], [1.35, 1.6, 0.3], [1.1, 2.0, 0.6], [1.2, 2.2, 0.785]],
    }
    d["grid"] = {"points": 401}
    return scenario_from_dict(d)


def rng_scenario_dict(seed: int, points: int = 151) -> dict[str, Any]:
    """A random perturbation of the paper cell (may be unreachable: callers filter)."""
    rng = np.random.default_rng(seed)
    d = variant()
    d["name"] = f"random-{seed}"
    d["grid"] = {"points": points}
    d["object"]["mass"] = float(rng.uniform(5, 30))
    d["object"]["inertia"] = float(rng.uniform(1, 6))
    y0 = float(rng.uniform(1.0, 1.4))
    x0 = float(rng.uniform(1.0, 1.4))
    d["path"] = {
        "kind": "line",
        "start": [x0, y0, float(rng.uniform(-0.3, 0.3))],
        "end": [
            x0 + float(rng.uniform(-0.3, 0.3)),
            y0 + float(rng.uniform(0.3, 1.0)),
            float(rng.uniform(-0.8, 0.8)),
        ],
    }
    for r in d["robots"]:
        r["torque_limits"] = [float(v * rng.uniform(0.8, 1.6)) for v in r["torque_limits"]]
        r["link_masses"] = [float(v * rng.uniform(0.6, 1.4)) for v in r["link_masses"]]
    return d


def random_plans(
    seed: int, strategies: tuple[str, ...], points: int = 101, internal_force: float | None = None
):
    """``(scenario, problem, {strategy: result})`` for a random cell, or ``None`` when the
    random cell is bad input (unreachable, not holdable): hypothesis callers ``assume``."""
    from colift import ColiftError, plan

    try:
        sc = scenario_from_dict(rng_scenario_dict(seed, points=points))
        if internal_force is not None:
            sc = sc.with_limits(internal_force=internal_force)
        pb = build_problem(sc)
        # the collocation plans on the uniform grid, which is what the oracles solve
        return sc, pb, {name: plan(sc, name, problem=pb, check=False) for name in strategies}
    except ColiftError:
        return None
