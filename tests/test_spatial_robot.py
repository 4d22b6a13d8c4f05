"""URDF arms: named models, limits from the URDF, base placement, and one-line errors."""

from __future__ import annotations

import importlib.metadata
import logging
import re

import numpy as np
import pinocchio as pin
import pytest

from colift.errors import RobotModelError, ScenarioError
from colift.robots.spatial.robot import KNOWN_MODELS, SpatialRobotSpec, load_arm, model_path

UR5_Q = (-0.16, -1.25, 2.07, -2.40, -1.57, -1.23)
PANDA_LOCK = (("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0), ("panda_joint7", 0.3))
PANDA_Q = (0.0, -0.3, 0.0, -2.0, 0.0, 1.8)


def spec(**kw):
    d = dict(
        name="left",
        model="ur5",
        tool_frame="tool0",
        base_xyz=(0.12, -0.62, 0.0),
        base_rpy=(0.0, 0.0, 0.5),
        grasp_xyz=(0.0, -0.35, 0.002),
        grasp_rpy=(np.pi, 0.0, 0.0),
        q_init=UR5_Q,
    )
    d.update(kw)
    return SpatialRobotSpec(**d)


def panda(**kw):
    d = dict(model="panda", tool_frame="panda_hand_tcp", q_init=PANDA_Q, locked_joints=PANDA_LOCK)
    d.update(kw)
    return spec(**d)


# What example-robot-data 6.0.0 carries (read from the URDF files, not from colift).
URDF_LIMITS = {
    "ur3": ([330, 330, 150, 54, 54, 54], [2.16, 2.16, 3.15, 3.2, 3.2, 3.2]),
    "ur5": ([150, 150, 150, 28, 28, 28], [3.15, 3.15, 3.15, 3.2, 3.2, 3.2]),
    "ur10": ([330, 330, 150, 54, 54, 54], [2.16, 2.16, 3.15, 3.2, 3.2, 3.2]),
    "panda": ([87, 87, 87, 87, 12, 12], [2.175, 2.175, 2.175, 2.175, 2.61, 2.61]),
}


@pytest.mark.parametrize("model", sorted(KNOWN_MODELS))
def test_models_load_with_urdf_limits(model, caplog):
    sp = panda() if model == "panda" else spec(model=model)
    with caplog.at_level(logging.WARNING, logger="colift.robots.spatial.robot"):
        arm = load_arm(sp)
    assert arm.nv == 6 and len(arm.joint_names) == 6
    eff, vel = URDF_LIMITS[model]
    assert np.allclose(arm.torque_limits, eff) and np.allclose(arm.velocity_limits, vel)
    # the UR3's are the UR10's: a warning says so
    assert ("UR10's limits" in caplog.text) == (model == "ur3")


def test_explicit_limits_override_and_silence_the_ur3_warning(caplog):
    tl, vl = (56, 56, 28, 12, 12, 12), (3.14, 3.14, 3.14, 6.28, 6.28, 6.28)
    with caplog.at_level(logging.WARNING, logger="colift.robots.spatial.robot"):
        arm = load_arm(spec(model="ur3", torque_limits=tl, velocity_limits=vl))
    assert np.allclose(arm.torque_limits, tl) and np.allclose(arm.velocity_limits, vl)
    assert np.allclose(arm.urdf_torque_limits, URDF_LIMITS["ur3"][0])
    assert caplog.text == ""


def test_base_places_the_root_link():
    arm = load_arm(spec())
    data = arm.model.createData()
    q = np.array(UR5_Q)
    pin.framesForwardKinematics(arm.model, data, q)
    plain = pin.buildModelFromUrdf(str(arm.urdf))
    pdata = plain.createData()
    pin.framesForwardKinematics(plain, pdata, q)
    f = arm.tool_frame_id
    expected = spec().base * pdata.oMf[plain.getFrameId("tool0")]
    assert np.allclose(data.oMf[f].homogeneous, expected.homogeneous, rtol=0, atol=1e-14)
    root = arm.model.getFrameId("world")  # the URDF's root link
    assert np.allclose(data.oMf[root].homogeneous, spec().base.homogeneous)


def test_gravity_stays_world_minus_z_for_a_tilted_base():
    """G(q) of an arm whose base is turned upside down and tilted equals G(q) of the
    unplaced URDF with gravity expressed in the base's axes."""
    rpy = (2.5, -0.4, 1.0)
    arm = load_arm(spec(base_rpy=rpy, base_xyz=(0.3, 0.1, 1.2)), gravity=9.81)
    plain = pin.buildModelFromUrdf(str(arm.urdf))
    Rb = spec(base_rpy=rpy).base.rotation
    plain.gravity.linear = Rb.T @ np.array([0, 0, -9.81])
    q = np.array([0.3, -1.0, 1.4, -0.2, 0.9, 0.4])
    z = np.zeros(6)
    G1 = pin.rnea(arm.model, arm.model.createData(), q, z, z)
    G2 = pin.rnea(plain, plain.createData(), q, z, z)
    assert np.allclose(G1, G2, rtol=0, atol=1e-10) and np.abs(G1).max() > 1


def test_model_path_inside_the_wheel():
    p = model_path("ur5")
    assert p.is_file() and p.name == "ur5_robot.urdf"


def _one_line(exc):
    assert "\n" not in str(exc)
    return str(exc)


def test_missing_extra_says_how_to_install(monkeypatch):
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "files", missing)
    with pytest.raises(RobotModelError, match=re.escape("pip install 'colift[robots]'")):
        load_arm(spec())


def test_unknown_model_lists_the_known_ones():
    with pytest.raises(RobotModelError) as e:
        spec(model="ur7")
    msg = _one_line(e.value)
    assert "robots['left'].model" in msg and "panda, ur10, ur3, ur5" in msg


def test_missing_and_broken_urdf(tmp_path):
    with pytest.raises(RobotModelError, match="does not exist") as e:
        load_arm(spec(model=None, urdf=str(tmp_path / "nope.urdf")))
    assert "robots['left'].urdf" in _one_line(e.value)
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(RobotModelError, match="does not parse") as e:
        load_arm(spec(model=None, urdf=str(bad)))
    _one_line(e.value)


def test_unknown_tool_frame_lists_frames():
    with pytest.raises(RobotModelError) as e:
        load_arm(spec(tool_frame="flange"))
    msg = _one_line(e.value)
    assert "robots['left'].tool_frame" in msg and "tool0" in msg and "wrist_3_link" in msg


def test_wrong_number_of_free_joints():
    with pytest.raises(RobotModelError) as e:  # a Panda has 9 (7 + 2 fingers)
        load_arm(spec(model="panda", tool_frame="panda_hand_tcp", q_init=PANDA_Q))
    msg = _one_line(e.value)
    assert "9 free joints" in msg and "redundancy resolution is a later step" in msg
    with pytest.raises(RobotModelError, match="5 free joints"):
        load_arm(spec(locked_joints=(("wrist_3_joint", 0.0),), q_init=UR5_Q[:5]))


def test_unknown_locked_joint_lists_joints():
    with pytest.raises(RobotModelError) as e:
        load_arm(panda(locked_joints=PANDA_LOCK + (("panda_joint9", 0.0),)))
    msg = _one_line(e.value)
    assert "panda_joint9" in msg and "panda_joint1" in msg


def test_locked_value_outside_limits():
    lock = (("panda_finger_joint1", 0.0), ("panda_finger_joint2", 0.0), ("panda_joint4", 0.0))
    with pytest.raises(ScenarioError, match="locked_joints.panda_joint4"):
        load_arm(panda(locked_joints=lock))


def test_q_init_length_and_limits():
    with pytest.raises(ScenarioError, match=r"robots\['left'\].q_init: expected 6") as e:
        load_arm(spec(q_init=UR5_Q[:5]))
    _one_line(e.value)
    with pytest.raises(ScenarioError, match="elbow_joint = 3.5 is outside"):
        load_arm(spec(q_init=(0, -1, 3.5, 0, 1, 0)))
    with pytest.raises(ScenarioError, match="q_init"):
        spec(q_init=(0, -1, float("nan"), 0, 1, 0))


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"torque_limits": (1, 2, 3)}, "torque_limits"),
        ({"velocity_limits": (1, 2, 3, 4, 5, 6, 7)}, "velocity_limits"),
        ({"acceleration_limits": (1, 2, 3, 4, 5, -6)}, "acceleration_limits"),
        ({"torque_limits": (1, 2, 3, 4, 5, float("nan"))}, "torque_limits"),
        ({"base_rpy": (0, 0)}, "base.rpy"),
        ({"grasp_xyz": (0, 0, 0, 1)}, "grasp.xyz"),
        ({"base_xyz": (0, float("nan"), 0)}, "base.xyz"),
        ({"friction": (1, 1, 1)}, "friction"),
    ],
)
def test_bad_fields_name_robot_and_field(kw, field):
    with pytest.raises(ScenarioError) as e:
        spec(**kw)
    assert e.value.field == f"robots['left'].{field}"
    _one_line(e.value)


def test_zero_urdf_limits_need_explicit_ones(tmp_path):
    text = model_path("ur5").read_text()
    text = text.replace('effort="28.0"', 'effort="0"', 1).replace(
        'velocity="3.15"', 'velocity="0"', 1
    )
    path = tmp_path / "ur5_zero.urdf"
    path.write_text(text)
    with pytest.raises(RobotModelError, match="set torque_limits explicitly") as e:
        load_arm(spec(model=None, urdf=str(path)))
    assert "wrist_1_joint" in _one_line(e.value)
    with pytest.raises(RobotModelError, match="set velocity_limits explicitly"):
        load_arm(spec(model=None, urdf=str(path), torque_limits=(1,) * 6))
    arm = load_arm(
        spec(model=None, urdf=str(path), torque_limits=(1,) * 6, velocity_limits=(2,) * 6)
    )
    assert np.allclose(arm.velocity_limits, 2)
