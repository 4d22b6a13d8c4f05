"""The spatial schema of colift's scenario reader (``load_scenario``,
``scenario_from_dict``) on ur5-demo, and one-line errors."""

from __future__ import annotations

import copy
import tomllib
from importlib import resources

import pytest
from test_spatial_reference import TOML

from colift import load_scenario, scenario_from_dict
from colift.errors import RobotModelError, ScenarioError


@pytest.fixture()
def demo():
    return tomllib.loads(TOML.read_text())


def test_reads_ur5_demo():
    sc = load_scenario(TOML)
    assert sc.kind.name == "spatial" and sc.name == "ur5-demo"
    assert sc.grid_points == 201 and list(sc.robot_names) == ["left", "right"]
    assert sc.path.kind == "spline" and len(sc.path.xyz) == 3
    assert sc.mass == 4.0


def test_locked_joints_table_and_list():
    """A table ``{joint = value}`` or a list of names (locked at 0). Exactly 6 free joints
    must remain, so this is a Panda (7 arm joints, 2 fingers), not ur5-demo's UR5."""
    text = resources.files("colift.scenarios").joinpath("panda-pair.toml").read_text()
    d = tomllib.loads(text)
    fingers = ("panda_finger_joint1", "panda_finger_joint2")
    d["robots"][0]["locked_joints"] = {fingers[0]: 0.0, fingers[1]: 0.0, "panda_joint7": 0.2}
    assert scenario_from_dict(d).robots[0].locked_joints == (
        (fingers[0], 0.0),
        (fingers[1], 0.0),
        ("panda_joint7", 0.2),
    )
    d["robots"][0]["locked_joints"] = [*fingers, "panda_joint7"]
    assert scenario_from_dict(d).robots[0].locked_joints == (
        (fingers[0], 0.0),
        (fingers[1], 0.0),
        ("panda_joint7", 0.0),
    )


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
        (lambda d: d["robots"][1].update(name="left"), "robots.name", ScenarioError),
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
        (  # a UR5 has 6 joints: locking one leaves 5 free
            lambda d: d["robots"][0].update(locked_joints={"wrist_3_joint": 0.2}),
            "robots['left'].locked_joints",
            RobotModelError,
        ),
    ],
)
def test_bad_fields(demo, change, field, exc):
    d = copy.deepcopy(demo)
    change(d)
    with pytest.raises(exc) as e:
        scenario_from_dict(d)
    assert e.value.field == field and "\n" not in str(e.value)
