"""The small spatial scenario reader: ur5-demo's schema, and one-line errors."""

from __future__ import annotations

import copy
import tomllib

import pytest
from test_spatial_reference import TOML

from colift.errors import RobotModelError, ScenarioError
from colift.robots.spatial.scenario import load_spatial_scenario, spatial_scenario_from_dict


@pytest.fixture()
def demo():
    return tomllib.loads(TOML.read_text())


def test_reads_ur5_demo():
    sc = load_spatial_scenario(TOML)
    assert sc.grid_points == 201 and [r.name for r in sc.robots] == ["left", "right"]
    assert sc.path.kind == "spline" and len(sc.path.xyz) == 3
    assert sc.panel.mass == 4.0


def test_locked_joints_table_and_list(demo):
    d = copy.deepcopy(demo)
    d["robots"][0]["locked_joints"] = {"wrist_3_joint": 0.2}
    assert spatial_scenario_from_dict(d).robots[0].locked_joints == (("wrist_3_joint", 0.2),)
    d["robots"][0]["locked_joints"] = ["wrist_3_joint"]
    assert spatial_scenario_from_dict(d).robots[0].locked_joints == (("wrist_3_joint", 0.0),)


@pytest.mark.parametrize(
    ("change", "field", "exc"),
    [
        (lambda d: d["robots"][1]["base"].pop("rpy"), "robots['right'].base", ScenarioError),
        (lambda d: d["robots"][1].update(model="kuka"), "robots['right'].model", RobotModelError),
        (
            lambda d: d["robots"][0]["grasp"].update(rpy=[0, 0]),
            "robots['left'].grasp.rpy",
            ScenarioError,
        ),
        (lambda d: d["robots"][1].update(name="left"), "robots", ScenarioError),
        (
            lambda d: d["path"]["waypoints"][1].update(xyz=[0, float("nan"), 0]),
            "path.waypoints[1].xyz",
            ScenarioError,
        ),
        (lambda d: d["object"].update(inertia=[1, 2]), "object.inertia", ScenarioError),
        (lambda d: d["grid"].update(points=1), "grid.points", ScenarioError),
        (
            lambda d: d["robots"][0].update(torque_limits=[1, 2]),
            "robots['left'].torque_limits",
            ScenarioError,
        ),
    ],
)
def test_bad_fields(demo, change, field, exc):
    d = copy.deepcopy(demo)
    change(d)
    with pytest.raises(exc) as e:
        spatial_scenario_from_dict(d)
    assert e.value.field == field and "\n" not in str(e.value)
