"""Kinematics against finite differences and against Pinocchio's frame Jacobian."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import variant

from colift import SingularPoseError, UnreachablePoseError, scenario_from_dict
from colift.core.path import sample_in_plane
from colift.robots.planar.kinematics import (
    forward_kinematics,
    grasp_path,
    joint_path,
    tool_jacobian,
)
from colift.robots.planar.model import TOOL_FRAME, build_model


def _fk_pose(robot, q):
    pts = forward_kinematics(robot, q)
    return np.column_stack([pts[:, -1, :], q.sum(axis=1)])


@pytest.mark.parametrize("fixture", ["paper", "spline_scenario"])
def test_ik_reproduces_grasp_pose(request, fixture):
    sc = request.getfixturevalue(fixture)
    ps = sample_in_plane(sc.path, np.linspace(0, 1, 201))
    for rob in sc.robots:
        jp = joint_path(rob, ps)
        pose = _fk_pose(rob, jp.q)
        assert np.allclose(pose[:, :2], jp.X[:, :2], rtol=0, atol=1e-12)
        assert np.allclose(np.angle(np.exp(1j * (pose[:, 2] - jp.X[:, 2]))), 0, rtol=0, atol=1e-12)
        assert np.all(np.sign(np.sin(jp.q[:, 1])) == rob.elbow)


def test_jacobian_finite_differences(paper):
    rng = np.random.default_rng(0)
    rob = paper.robots[0]
    q = rng.uniform(-2, 2, size=(20, 3))
    J = tool_jacobian(rob, q)
    h = 1e-6
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = h
        fd = (_fk_pose(rob, q + dq) - _fk_pose(rob, q - dq)) / (2 * h)
        assert np.allclose(J[:, :, j], fd, rtol=0, atol=1e-8)


def test_jacobian_matches_pinocchio(paper):
    rob = paper.robots[1]
    model = build_model(rob, paper.gravity)
    data = model.createData()
    fid = model.getFrameId(TOOL_FRAME)
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2, 2, size=(10, 3)):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        Jp = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        ours = tool_jacobian(rob, q[None])[0]
        assert np.allclose(ours, Jp[[0, 1, 5], :], rtol=0, atol=1e-12)
        assert np.allclose(data.oMf[fid].translation[:2], forward_kinematics(rob, q)[0, -1])


@pytest.mark.parametrize("fixture", ["paper", "spline_scenario"])
def test_path_derivatives_finite_differences(request, fixture):
    """q′ and q″ against central differences of the IK along s."""
    sc = request.getfixturevalue(fixture)
    s = np.linspace(0.05, 0.95, 37)
    h = 1e-4
    for rob in sc.robots:
        jp = joint_path(rob, sample_in_plane(sc.path, s))
        jp_p = joint_path(rob, sample_in_plane(sc.path, s + h))
        jp_m = joint_path(rob, sample_in_plane(sc.path, s - h))
        dq_fd = (jp_p.q - jp_m.q) / (2 * h)
        ddq_fd = (jp_p.q - 2 * jp.q + jp_m.q) / h**2
        assert np.allclose(jp.dq, dq_fd, rtol=0, atol=1e-6)
        assert np.allclose(jp.ddq, ddq_fd, rtol=0, atol=1e-4)
        X, dX, ddX = grasp_path(rob, sample_in_plane(sc.path, s))
        Xp, _, _ = grasp_path(rob, sample_in_plane(sc.path, s + h))
        Xm, _, _ = grasp_path(rob, sample_in_plane(sc.path, s - h))
        assert np.allclose(dX, (Xp - Xm) / (2 * h), rtol=0, atol=1e-7)
        assert np.allclose(ddX, (Xp - 2 * X + Xm) / h**2, rtol=0, atol=1e-4)


def test_unreachable_pose_names_robot_and_s():
    sc = scenario_from_dict(variant(**{"path.end": [1.2, 4.0, 0.0]}))
    ps = sample_in_plane(sc.path, np.linspace(0, 1, 101))
    with pytest.raises(UnreachablePoseError) as ei:
        joint_path(sc.robots[0], ps)
    assert ei.value.robot == "left"
    assert 0 < ei.value.s <= 1
    assert "robot 'left' at s=" in str(ei.value)


def test_singular_pose_detected():
    # put the left wrist exactly at full stretch at s = 0
    d = variant()
    d["robots"][0]["base"] = [1.2 - 0.5 - 0.25 - 3.0, 1.2]
    sc = scenario_from_dict(d)
    ps = sample_in_plane(sc.path, np.linspace(0, 1, 11))
    with pytest.raises(SingularPoseError) as ei:
        joint_path(sc.robots[0], ps)
    assert ei.value.s == 0.0
    assert "singular" in str(ei.value)


def test_inv3_matches_lapack_on_random_matrices():
    """The adjugate inverse used for the 3R Jacobian and planar WWᵀ equals LAPACK's
    (a wrong cofactor or a transposed adjugate fails it)."""
    from colift.core.arrays import inv3

    rng = np.random.default_rng(7)
    A = rng.normal(size=(500, 3, 3)) + 2.0 * np.eye(3)
    np.testing.assert_allclose(inv3(A), np.linalg.inv(A), rtol=1e-10, atol=1e-12)


def _pose_at_elbow_cosine(rob, c2: float) -> np.ndarray:
    """A tool pose (φ = 0) whose wrist lies where ``cos q2 = c2`` (law of cosines, by
    hand), along the x axis from the base."""
    L1, L2, L3 = rob.link_lengths
    d = np.sqrt(L1**2 + L2**2 + 2.0 * L1 * L2 * c2)
    return np.array([[rob.base[0] + d + L3, rob.base[1], 0.0]])


@pytest.mark.parametrize(
    "c2, error",
    [
        (1.0 + 2e-11, UnreachablePoseError),  # just outside the annulus: not "singular"
        (np.sqrt(1.0 - 0.5e-3**2), SingularPoseError),  # |sin q2| = 0.5e-3 < 1e-3
        (np.sqrt(1.0 - 2e-3**2), None),  # |sin q2| = 2e-3: a pose
    ],
)
def test_reach_and_singularity_thresholds_by_hand(c2, error):
    from colift import load_scenario
    from colift.robots.planar.kinematics import inverse_kinematics

    rob = load_scenario("paper").robots[0]
    X = _pose_at_elbow_cosine(rob, c2)
    if error is None:
        q = inverse_kinematics(rob, X, np.zeros(1))
        assert abs(np.sin(q[0, 1])) == pytest.approx(2e-3, rel=1e-6)
        return
    with pytest.raises(error):
        inverse_kinematics(rob, X, np.zeros(1))
