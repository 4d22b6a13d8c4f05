"""Numeric IK along the path: forward kinematics, J, q′, q″ against finite differences,
and the errors for unreachable, singular and out-of-limit poses."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from colift.core.path import PanelPath, PoseSamples, attached, sample_pose
from colift.errors import JointLimitError, SingularPoseError, UnreachablePoseError
from colift.native import COMPILED
from colift.robots.spatial.ik import check_joint_limits, joint_path_spatial
from colift.robots.spatial.robot import SpatialRobotSpec, load_arm, model_path

DEMO_PATH = PanelPath(
    "spline",
    ((0.55, 0.0, 0.12), (0.53, 0.03, 0.22), (0.50, 0.02, 0.32)),
    ((0.0, 0.0, 0.0), (0.05, 0.04, 0.15), (0.0, 0.10, 0.25)),
)
LEFT = SpatialRobotSpec(
    name="left",
    model="ur5",
    tool_frame="tool0",
    base_xyz=(0.12, -0.62, 0.0),
    base_rpy=(0.0, 0.0, 0.5),
    grasp_xyz=(0.0, -0.35, 0.002),
    grasp_rpy=(np.pi, 0.0, 0.0),
    q_init=(-0.16, -1.25, 2.07, -2.40, -1.57, -1.23),
)


def tool_samples(spec, path, s):
    g = spec.grasp
    return attached(sample_pose(path, s), g.translation, g.rotation)


@pytest.fixture(scope="module")
def left():
    arm = load_arm(LEFT)
    s = np.linspace(0, 1, 201)
    return arm, joint_path_spatial(arm, tool_samples(LEFT, DEMO_PATH, s))


def _fk(arm, q):
    model = arm.model
    data = model.createData()  # independent of the IK's data
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[arm.tool_frame_id]


def test_forward_kinematics_hits_the_grasp_poses(left):
    arm, jp = left
    for k in range(len(jp.tool.s)):
        T = _fk(arm, jp.q[k])
        assert np.abs(T.translation - jp.tool.p[k]).max() < 1e-9
        assert np.abs(T.rotation - jp.tool.R[k]).max() < 1e-9
    assert np.abs(np.diff(jp.q, axis=0)).max() < 0.05  # continuous, not wrapped


def test_predictor_leaves_one_newton_step(left):
    """On this 201-point grid the predictor q + q′Δs + ½q″Δs² leaves one Newton step per
    point (starting from the previous q instead takes two everywhere)."""
    _, jp = left
    assert np.all(jp.iterations[1:] == 1)


def test_jacobian_against_finite_differences(left):
    arm, jp = left
    h = 1e-6
    for k in (0, 77, 200):
        q = jp.q[k]
        J_fd = np.empty((6, 6))
        for j in range(6):
            e = np.zeros(6)
            e[j] = h
            Tp, Tm = _fk(arm, q + e), _fk(arm, q - e)
            J_fd[:3, j] = (Tp.translation - Tm.translation) / (2 * h)
            J_fd[3:, j] = Rotation.from_matrix(Tp.rotation @ Tm.rotation.T).as_rotvec() / (2 * h)
        assert np.allclose(jp.J[k], J_fd, rtol=0, atol=1e-8)


@pytest.mark.parametrize("k", [20, 91, 166])  # not at the spline's knot s = 0.5 (q‴ jumps)
def test_dq_ddq_against_finite_differences(left, k):
    arm, jp = left
    h = 1e-4
    s = jp.tool.s[k] + np.array([-2 * h, -h, 0.0, h, 2 * h])
    spec = dataclasses.replace(LEFT, q_init=tuple(jp.q[k] - 2 * h * jp.dq[k]))
    fd = joint_path_spatial(load_arm(spec), tool_samples(LEFT, DEMO_PATH, s))
    assert np.allclose(fd.q[2], jp.q[k], rtol=0, atol=1e-9)
    q = fd.q
    dq_fd = (-q[4] + 8 * q[3] - 8 * q[1] + q[0]) / (12 * h)
    ddq_fd = (-q[4] + 16 * q[3] - 30 * q[2] + 16 * q[1] - q[0]) / (12 * h * h)
    assert np.allclose(jp.dq[k], dq_fd, rtol=0, atol=1e-8)
    assert np.allclose(jp.ddq[k], ddq_fd, rtol=0, atol=1e-5)
    assert np.allclose(jp.ddq[k], (fd.dq[3] - fd.dq[1]) / (2 * h), rtol=0, atol=1e-7)


def test_unreachable_names_robot_and_s():
    far = PanelPath("line", ((2.5, 0.0, 0.5), (2.6, 0.0, 0.5)), ((0, 0, 0), (0, 0, 0)))
    with pytest.raises(UnreachablePoseError) as e:
        joint_path_spatial(load_arm(LEFT), tool_samples(LEFT, far, np.linspace(0, 1, 5)))
    assert e.value.robot == "left" and e.value.s == 0.0
    assert "\n" not in str(e.value)
    away = PanelPath("line", ((0.55, 0.0, 0.12), (0.55, -1.5, 0.12)), ((0, 0, 0), (0, 0, 0)))
    with pytest.raises(UnreachablePoseError) as e:
        joint_path_spatial(load_arm(LEFT), tool_samples(LEFT, away, np.linspace(0, 1, 101)))
    assert 0.0 < e.value.s < 1.0 and "robot 'left'" in str(e.value)


def test_singular_pose_names_the_wrist():
    arm = load_arm(LEFT)
    q_sing = np.array([-0.2, -1.3, 1.9, -2.1, 0.0, -1.3])  # wrist_2 = 0: wrist singularity
    T = _fk(arm, q_sing)
    N = 3
    tool = PoseSamples(
        s=np.linspace(0, 1, N),
        p=np.tile(T.translation, (N, 1)),
        dp=np.zeros((N, 3)),
        ddp=np.zeros((N, 3)),
        R=np.tile(T.rotation, (N, 1, 1)),
        w1=np.zeros((N, 3)),
        w2=np.zeros((N, 3)),
    )
    seed = dataclasses.replace(LEFT, q_init=tuple(q_sing + 1e-3))
    with pytest.raises(SingularPoseError) as e:
        joint_path_spatial(load_arm(seed), tool)
    msg = str(e.value)
    assert e.value.robot == "left" and "smallest singular value" in msg
    assert "wrist_1_joint" in msg or "wrist_3_joint" in msg


def test_joint_position_limit_names_joint_and_s(tmp_path):
    # the elbow goes from 2.07 down to ~1.8 on this path: a lower limit of 1.95 is hit mid-way
    text = model_path("ur5").read_text()
    old = 'lower="-3.14159265359" upper="3.14159265359"'
    assert text.count(old) == 1
    path = tmp_path / "ur5_elbow.urdf"
    path.write_text(text.replace(old, 'lower="1.95" upper="3.14159265359"'))
    spec = dataclasses.replace(LEFT, model=None, urdf=str(path))
    with pytest.raises(JointLimitError) as e:
        joint_path_spatial(load_arm(spec), tool_samples(LEFT, DEMO_PATH, np.linspace(0, 1, 201)))
    assert "elbow_joint" in str(e.value) and 0.0 < e.value.s < 1.0 and e.value.robot == "left"


def test_check_joint_limits_reports_first_point():
    arm = load_arm(LEFT)
    q = np.zeros((4, 6))
    q[2, 2] = 3.3
    q[3, 0] = 7.0
    with pytest.raises(JointLimitError, match=r"s=0\.5.*elbow_joint = 3\.3"):
        check_joint_limits(arm, q, np.array([0.0, 0.25, 0.5, 0.75]))


def test_reduced_panda_follows_a_path():
    spec = SpatialRobotSpec(
        name="p",
        model="panda",
        tool_frame="panda_hand_tcp",
        base_xyz=(0.0, -0.55, 0.0),
        base_rpy=(0.0, 0.0, np.pi / 2),
        grasp_xyz=(0.0, -0.25, 0.0),
        grasp_rpy=(np.pi, 0.0, 0.0),
        q_init=(0.0, 0.2, 0.0, -2.0, 0.0, 2.2),
        locked_joints=(
            ("panda_finger_joint1", 0.0),
            ("panda_finger_joint2", 0.0),
            ("panda_joint7", 0.785),
        ),
    )
    arm = load_arm(spec)
    pin.framesForwardKinematics(arm.model, d := arm.model.createData(), arm.q_init)
    T0 = d.oMf[arm.tool_frame_id] * spec.grasp.inverse()  # panel pose held at q_init
    from colift.core.pose import xyz_rpy_from_pose

    xyz, rpy = xyz_rpy_from_pose(T0)
    path = PanelPath(
        "line", (tuple(xyz), tuple(xyz + [0.05, 0.05, 0.1])), (tuple(rpy), tuple(rpy + 0.1))
    )
    jp = joint_path_spatial(arm, tool_samples(spec, path, np.linspace(0, 1, 51)))
    for k in (0, 25, 50):
        T = _fk(arm, jp.q[k])
        assert np.abs(T.translation - jp.tool.p[k]).max() < 1e-9
        assert np.abs(T.rotation - jp.tool.R[k]).max() < 1e-9


def _joint_path_reference(arm, tool):
    """The IK loop without the inlined Newton step: solve_ik at every point from the
    predictor, ``q′``, ``q″`` by ``np.linalg.solve`` (the slow route)."""
    from colift.robots.spatial.ik import solve_ik

    model, fid = arm.model, arm.tool_frame_id
    data = model.createData()
    s, dX, ddX = tool.s, tool.twist1, tool.twist2
    out = {n: [] for n in ("q", "dq", "ddq", "J", "it")}
    q = arm.q_init.copy()
    for k in range(s.shape[0]):
        if k:
            h = s[k] - s[k - 1]
            q = q + h * (out["dq"][-1] + 0.5 * h * out["ddq"][-1])
        target = pin.SE3(tool.R[k], tool.p[k])
        q, it, res = solve_ik(arm, data, target, q, max_iter=200 if k == 0 else 30)
        assert res < 1e-10
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        dq = np.linalg.solve(J, dX[k])
        pin.forwardKinematics(model, data, q, dq, np.zeros(6))
        acc = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        ddq = np.linalg.solve(J, ddX[k] - acc.vector)
        for n, v in zip(out, (q, dq, ddq, J, it), strict=True):
            out[n].append(v)
    return {n: np.array(v) for n, v in out.items()}


@pytest.mark.parametrize("N", [201, 12])  # 12: large steps, more than one iteration
def test_fast_ik_loop_equals_solve_ik_at_every_point(N):
    """joint_path_spatial inlines solve_ik's first Newton step; the same path, point by
    point, and the same iteration counts as solve_ik alone."""
    arm = load_arm(LEFT)
    tool = tool_samples(LEFT, DEMO_PATH, np.linspace(0, 1, N))
    jp = joint_path_spatial(arm, tool)
    ref = _joint_path_reference(arm, tool)
    assert np.array_equal(jp.iterations, ref["it"])
    if N == 12:
        assert jp.iterations[1:].max() > 1
    for n in ("q", "dq", "ddq", "J"):
        assert np.allclose(getattr(jp, n), ref[n], rtol=0, atol=1e-12), n


def test_singular_check_cholesky_agrees_with_eigenvalues():
    """_check_singular's Cholesky shortcut raises exactly where σ_min < tol."""
    from colift.errors import SingularPoseError
    from colift.robots.spatial.singular import _check_singular, _sigma_min

    arm = load_arm(LEFT)
    rng = np.random.default_rng(3)
    tol = 1e-3
    for f in (0.5, 1.0 - 1e-6, 1.0 + 1e-6, 1.0 + 1e-3, 2.0):
        U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        J = np.tile(np.eye(6), (4, 1, 1))
        J[2] = U @ np.diag([2.0, 1.5, 1.0, 0.7, 0.3, f * tol]) @ V.T
        assert (_sigma_min(J)[2] < tol) == (f < 1.0)
        if f < 1.0:
            with pytest.raises(SingularPoseError) as e:
                _check_singular(arm, J, np.linspace(0, 1, 4), tol)
            assert e.value.s == pytest.approx(2 / 3)
        else:
            _check_singular(arm, J, np.linspace(0, 1, 4), tol)
    jp = joint_path_spatial(arm, tool_samples(LEFT, DEMO_PATH, np.linspace(0, 1, 21)))
    assert jp.sigma_min.shape == (21,) and np.all(jp.sigma_min > tol)
    svd = np.linalg.svd(jp.J, compute_uv=False)[:, -1]
    assert np.allclose(jp.sigma_min, svd, rtol=0, atol=1e-9)


def test_hermite_seeds_reproduce_a_quintic():
    """The seeds interpolate q, q′, q″ at the interval ends exactly (quintic Hermite):
    a quintic is reproduced; beyond the grid, the end node's Taylor predictor."""
    from colift.robots.spatial.chain import hermite_seeds

    c = np.random.default_rng(0).normal(size=(6, 6))

    def poly(s, der=0):
        return np.stack([np.polyval(np.polyder(c[j], der), s) for j in range(6)], axis=1)

    g = np.array([0.0, 0.3, 0.35, 1.0])
    s = np.array([-0.05, 0.0, 0.1, 0.3, 0.33, 0.5, 0.99, 1.0, 1.02])
    seeds, dist = hermite_seeds(g, poly(g), poly(g, 1), poly(g, 2), s)
    np.testing.assert_allclose(seeds[1:-1], poly(s[1:-1]), rtol=0, atol=1e-13)
    np.testing.assert_allclose(dist, [0.05, 0.0, 0.1, 0.0, 0.02, 0.15, 0.01, 0.0, 0.02])
    h = 0.02
    taylor = poly(g[-1:]) + h * poly(g[-1:], 1) + 0.5 * h * h * poly(g[-1:], 2)
    np.testing.assert_allclose(seeds[-1], taylor[0], rtol=0, atol=1e-13)


PANDA = dataclasses.replace(
    LEFT,
    model="panda",
    tool_frame="panda_hand_tcp",
    q_init=(0.0, 0.2, 0.0, -2.0, 0.0, 2.2),
    locked_joints=(
        ("panda_finger_joint1", 0.0),
        ("panda_finger_joint2", 0.0),
        ("panda_joint7", 0.785),
    ),
)


@pytest.mark.parametrize("model", ["ur5", "panda"])
def test_vectorised_kinematics_against_pinocchio(model):
    """The vectorised forward kinematics, Jacobian and classical acceleration of the
    seeded IK against Pinocchio's at random joint positions and rates."""
    from colift.robots.spatial.chain import _batch_kinematics, _chain, _classical_acceleration

    spec = PANDA if model == "panda" else LEFT
    arm = load_arm(spec)
    chain = _chain(arm)
    assert chain is not None
    rng = np.random.default_rng(1)
    Q, V = rng.uniform(-3, 3, (40, 6)), rng.normal(size=(40, 6))
    R, p, J, axes = _batch_kinematics(chain, Q)
    acc = _classical_acceleration(axes, p, V)
    model_, fid = arm.model, arm.tool_frame_id
    data = model_.createData()
    for k in range(40):
        pin.computeJointJacobians(model_, data, Q[k])
        T = pin.updateFramePlacement(model_, data, fid)
        np.testing.assert_allclose(R[k], T.rotation, rtol=0, atol=1e-14)
        np.testing.assert_allclose(p[k], T.translation, rtol=0, atol=1e-14)
        Jp = pin.getFrameJacobian(model_, data, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[k], Jp, rtol=0, atol=1e-14)
        pin.forwardKinematics(model_, data, Q[k], V[k], np.zeros(6))
        a = pin.getFrameClassicalAcceleration(model_, data, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(acc[k], a.vector, rtol=0, atol=1e-13)


def test_seeded_vectorised_equals_the_loop():
    """Seeds checked and differentiated all at once give the loop's q, q′, q″, J; seeds
    that need Newton steps go through the loop and converge as there."""
    from colift.robots.spatial.chain import hermite_seeds

    arm = load_arm(LEFT)
    grid = joint_path_spatial(arm, tool_samples(LEFT, DEMO_PATH, np.linspace(0, 1, 201)))
    s = np.sort(np.random.default_rng(2).uniform(0, 1, 300))
    seeds, _ = hermite_seeds(grid.tool.s, grid.q, grid.dq, grid.ddq, s)
    seeds[::50] += 1e-6  # these need a Newton step
    tool = tool_samples(LEFT, DEMO_PATH, s)
    fast = joint_path_spatial(arm, tool, seeds=seeds)
    slow = joint_path_spatial(arm, tool, seeds=seeds, vectorised=False)
    assert np.array_equal(fast.iterations, slow.iterations)
    assert np.all(fast.iterations[::50] >= 1) and fast.iterations.sum() < 20
    for n in ("q", "dq", "ddq", "J"):
        np.testing.assert_allclose(getattr(fast, n), getattr(slow, n), rtol=0, atol=1e-12)


@pytest.mark.skipif(not COMPILED, reason="colift._chain was not built")
@pytest.mark.parametrize("model", ["ur5", "panda"])
def test_compiled_chain_against_pinocchio(model):
    """The compiled seed test (colift._chain) at the exact tool poses of random q: every
    point converges, and J, q′ = J⁻¹X′ and q″ = J⁻¹(X″ − J̇q′) agree with Pinocchio's
    world-aligned Jacobian and classical acceleration; seeds 1e-6 rad off do not
    converge. (A joint turned about the wrong axis or with the wrong sign, a joint
    given another's q, or a term of J̇q′ dropped fails here.)"""
    from colift.robots.spatial.chain import _chain, _seeded_batch

    arm = load_arm(PANDA if model == "panda" else LEFT)
    chain = _chain(arm)
    assert chain is not None
    rng = np.random.default_rng(4)
    model_, fid = arm.model, arm.tool_frame_id
    data = model_.createData()
    Q, Rt, pt, Jp = [], [], [], []
    while len(Q) < 60:  # well-conditioned poses (cond J < 50): q′, q″ to 1e-9 relative
        q = rng.uniform(-2.5, 2.5, 6)
        pin.computeJointJacobians(model_, data, q)
        T = pin.updateFramePlacement(model_, data, fid)
        J = pin.getFrameJacobian(model_, data, fid, pin.LOCAL_WORLD_ALIGNED)
        if np.linalg.cond(J) < 50:
            Q.append(q), Rt.append(T.rotation.copy()), pt.append(T.translation.copy())
            Jp.append(J)
    Q, Rt, pt, Jp = (np.array(a) for a in (Q, Rt, pt, Jp))
    M = Q.shape[0]
    dX, ddX = rng.normal(size=(M, 6)), rng.normal(size=(M, 6))
    tool = PoseSamples(
        s=np.linspace(0, 1, M),
        p=pt,
        dp=dX[:, :3],
        ddp=ddX[:, :3],
        R=Rt,
        w1=dX[:, 3:],
        w2=ddX[:, 3:],
    )
    seeds = Q.copy()
    seeds[::7] += 1e-6
    out = _seeded_batch(arm, chain, tool, seeds, backend="c")
    assert out is not None
    ok, q, dq, ddq, J, clear = out
    assert clear  # every J here is well conditioned
    assert np.array_equal(ok, np.arange(M) % 7 != 0)
    idx = np.flatnonzero(ok)
    np.testing.assert_array_equal(q, Q[idx])
    np.testing.assert_allclose(J, Jp[idx], rtol=0, atol=1e-14)
    dq_ref = np.linalg.solve(Jp[idx], dX[idx][..., None])[..., 0]
    np.testing.assert_allclose(dq, dq_ref, rtol=1e-9, atol=1e-11)
    for j, k in enumerate(idx):
        pin.forwardKinematics(model_, data, Q[k], dq_ref[j], np.zeros(6))
        acc = pin.getFrameClassicalAcceleration(model_, data, fid, pin.LOCAL_WORLD_ALIGNED)
        ddq_ref = np.linalg.solve(Jp[k], ddX[k] - acc.vector)
        np.testing.assert_allclose(ddq[j], ddq_ref, rtol=1e-9, atol=1e-10)


def _poses(arm, Q):
    """Tool targets (no motion) at the exact poses of the joint rows ``Q``."""
    Ts = [_fk(arm, q) for q in Q]
    z = np.zeros((len(Q), 3))
    return PoseSamples(
        s=np.linspace(0, 1, len(Q)),
        p=np.array([T.translation for T in Ts]).reshape(-1, 3),
        dp=z,
        ddp=z,
        R=np.array([T.rotation for T in Ts]).reshape(-1, 3, 3),
        w1=z,
        w2=z,
    )


@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize(
    ("wrist", "tol", "raises"),
    [(2e-4, None, True), (4e-3, None, False), (4e-3, 1e-2, True)],
    ids=["singular", "clear", "clear-of-1e-3-not-of-1e-2"],
)
def test_seeded_points_at_a_singular_pose_are_refused(backend, wrist, tol, raises):
    """Seeds that solve the IK exactly, one pose next to the wrist singularity (σ_min of
    J about 6e-5 and 1.2e-3): the batch (compiled: its own Cholesky test of every J)
    must still name it at its s, against the caller's singular_tol (the compiled test
    once cleared poses of the default 1e-3 only, whatever the tolerance)."""
    if backend == "c" and not COMPILED:
        pytest.skip("colift._chain was not built")
    from colift.robots.spatial.singular import SINGULAR_TOL, _sigma_min

    arm = load_arm(LEFT)
    Q = np.tile([-0.2, -1.3, 1.9, -2.1, 0.0, -1.3], (5, 1))
    Q[:, 4] = [0.5, 0.3, 0.1, wrist, 0.2]
    tool = _poses(arm, Q)
    kw = {} if tol is None else {"singular_tol": tol}
    limit = SINGULAR_TOL if tol is None else tol
    sig = _sigma_min(joint_path_spatial(arm, tool, seeds=Q, singular_tol=0.0).J)
    assert (sig[3] < limit) == raises and np.all(np.delete(sig, 3) > limit)  # the setup
    if raises:
        with pytest.raises(SingularPoseError) as e:
            joint_path_spatial(arm, tool, seeds=Q, backend=backend, **kw)
        assert e.value.s == pytest.approx(0.75)
    else:
        joint_path_spatial(arm, tool, seeds=Q, backend=backend, **kw)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_seeds_in_any_memory_order_and_bad_seeds(backend):
    """Seeds in Fortran order solve as in C order; seeds of the wrong shape or not
    finite are refused in one line; a bad singular_tol too; no points, no path."""
    if backend == "c" and not COMPILED:
        pytest.skip("colift._chain was not built")
    arm = load_arm(LEFT)
    Q = np.tile([-0.2, -1.3, 1.9, -2.1, 0.3, -1.3], (4, 1)) + np.arange(4)[:, None] * 0.01
    tool = _poses(arm, Q)
    ref = joint_path_spatial(arm, tool, seeds=Q, backend=backend)
    fort = joint_path_spatial(arm, tool, seeds=np.asfortranarray(Q), backend=backend)
    assert np.array_equal(fort.q, ref.q) and np.array_equal(fort.ddq, ref.ddq)
    for bad, what in ((Q[:3], r"got shape \(3, 6\)"), (Q[:, :5], r"got shape \(4, 5\)"),
                      (np.where(Q == Q[1, 2], np.nan, Q), "non-finite")):  # fmt: skip
        with pytest.raises(
            ValueError, match=r"seeds must be \(4, 6\) finite joint angles.*" + what
        ):
            joint_path_spatial(arm, tool, seeds=bad, backend=backend)
    for tol in (np.nan, -1.0, "1e-3"):
        with pytest.raises(ValueError, match="singular_tol must be a number >= 0"):
            joint_path_spatial(arm, tool, seeds=Q, backend=backend, singular_tol=tol)
    empty = joint_path_spatial(arm, _poses(arm, Q[:0]), seeds=Q[:0], backend=backend)
    assert empty.q.shape == (0, 6)


def test_tool_frame_on_the_base_is_singular_with_either_backend(monkeypatch):
    """A tool frame fixed to the base has no joints on its chain: J = 0. load_arm
    refuses it; past that check, both backends say so too (the compiled kernel takes
    chains of 1 to 6 joints only)."""
    from colift.errors import RobotModelError
    from colift.robots.spatial import robot

    spec = dataclasses.replace(LEFT, tool_frame="base_link")
    with pytest.raises(RobotModelError, match=r"tool_frame: no joint moves frame 'base_link'"):
        load_arm(spec)
    monkeypatch.setattr(robot, "_check_tool_moves", lambda *a: None)
    arm = load_arm(spec)
    tool = _poses(arm, np.zeros((3, 6)))
    for backend in ("python",) + (("c",) if COMPILED else ()):
        with pytest.raises(SingularPoseError):
            joint_path_spatial(arm, tool, seeds=np.zeros((3, 6)), backend=backend)
