"""Grasp offsets with ``py ≠ 0`` and grasp angles other than 0 and π.

Every shipped scenario grasps the panel on its x axis (``py = 0``) with angles 0 and
π, where a sign error on ``py`` or a dropped grasp angle changes nothing. Here the
left robot grasps at ``(−0.5, 0.08)`` m with angle 0.35 rad and the right one at
``(0.5, −0.06)`` m with angle 2.84 rad, and the expected values come from elsewhere:

- the moment arm ``r`` against the tool point from forward kinematics of the IK
  solution (and against ``R(θ) p`` written out here);
- the tool angle ``q1 + q2 + q3`` against ``θ + grasp_angle``;
- the moment row of ``W`` against ``Σ (r × f + n)`` with ``r`` from FK;
- the wrench the plan's grasps apply, ``W F``, against ``F₀`` derived by hand for the
  straight path: ``(m Δx s̈, m (Δy s̈ + g), I Δθ s̈)``;
- MuJoCo, whose welds hold the panel at the offset, rotated grasp sites.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import variant

from colift import plan, scenario_from_dict
from colift.core.path import sample_in_plane
from colift.output.simulate import SimSettings, simulate
from colift.problem.problem import build_problem
from colift.results.document import result_to_dict
from colift.robots.planar.kinematics import forward_kinematics

GRASPS = {0: ((-0.5, 0.08), 0.35), 1: ((0.5, -0.06), 2.84)}


def offset_scenario(points: int):
    d = variant(**{"grid.points": points})
    d["name"] = "offsets"
    for i, (p, ang) in GRASPS.items():
        d["robots"][i]["grasp"] = list(p)
        d["robots"][i]["grasp_angle"] = ang
    return scenario_from_dict(d)


@pytest.fixture(scope="module")
def pb():
    return build_problem(offset_scenario(201))


def _tool_points(pb):
    """Tool point of each robot from forward kinematics of the planned joints, (n, N, 2)."""
    return np.stack(
        [
            forward_kinematics(rob, jp.q)[:, -1, :]
            for rob, jp in zip(pb.scenario.robots, pb.joints, strict=True)
        ]
    )


def test_moment_arm_is_the_tool_point_from_forward_kinematics(pb):
    com = pb.path.X[:, :2]
    th = pb.path.X[:, 2]
    tools = _tool_points(pb)
    for i, ((px, py), _) in GRASPS.items():
        r_fk = tools[i] - com
        assert np.allclose(pb.grasp.r[:, i], r_fk, rtol=0, atol=1e-10)
        by_hand = np.column_stack(
            [np.cos(th) * px - np.sin(th) * py, np.sin(th) * px + np.cos(th) * py]
        )
        assert np.allclose(pb.grasp.r[:, i], by_hand, rtol=0, atol=1e-12)
        # the offset matters here: py moves the arm by |py| at every point
        assert np.abs(np.linalg.norm(r_fk, axis=1) - np.hypot(px, py)).max() < 1e-10
        assert abs(py) > 0.05


def test_tool_angle_is_panel_angle_plus_grasp_angle(pb):
    th = pb.path.X[:, 2]
    for i, (_, ang) in GRASPS.items():
        phi = pb.joints[i].q.sum(axis=1)
        diff = np.angle(np.exp(1j * (phi - th - ang)))
        assert np.abs(diff).max() < 1e-10


def test_moment_row_is_r_cross_f_plus_n(pb):
    rng = np.random.default_rng(3)
    F = rng.normal(size=(pb.N, 6)) * np.array([50, 50, 10, 50, 50, 10])
    r = _tool_points(pb) - pb.path.X[None, :, :2]  # (n, N, 2)
    total = np.einsum("nij,nj->ni", pb.grasp.W, F)
    f = F.reshape(pb.N, 2, 3)
    moment = sum(r[i, :, 0] * f[:, i, 1] - r[i, :, 1] * f[:, i, 0] + f[:, i, 2] for i in (0, 1))
    assert np.allclose(total[:, 2], moment, rtol=1e-12, atol=1e-9)
    assert np.allclose(total[:, :2], f[:, 0, :2] + f[:, 1, :2], rtol=0, atol=1e-12)


def _F0_by_hand(sc, u, x):
    """``F₀ = (m ẍ, m(ÿ + g), I θ̈)`` for ``X(s) = start + s (end − start)``: the
    acceleration is ``(end − start) s̈`` (``X″ = 0`` on a line)."""
    d = np.asarray(sc.path.waypoints[1]) - np.asarray(sc.path.waypoints[0])
    return np.column_stack(
        [sc.mass * d[0] * u, sc.mass * (d[1] * u + sc.gravity), sc.inertia * d[2] * u]
    )


@pytest.mark.parametrize("strategy", ["none", "optimal", "fuzzy"])
def test_grasp_wrenches_apply_the_panel_wrench(pb, strategy):
    res = plan(pb.scenario, strategy, problem=pb)
    assert res.status == "ok"
    u = np.append(res.sddot, res.sddot_end)
    F0 = _F0_by_hand(pb.scenario, u, res.sdot**2)
    # W built here from the FK moment arms, not taken from the problem
    r = _tool_points(pb) - pb.path.X[None, :, :2]
    Fw = res.wrenches  # (n, N, 3)
    fx = Fw[0, :, 0] + Fw[1, :, 0]
    fy = Fw[0, :, 1] + Fw[1, :, 1]
    n = sum(r[i, :, 0] * Fw[i, :, 1] - r[i, :, 1] * Fw[i, :, 0] + Fw[i, :, 2] for i in (0, 1))
    scale = np.abs(F0).max()
    assert np.allclose(np.column_stack([fx, fy, n]), F0, rtol=1e-9, atol=1e-9 * scale)
    assert res.torque_use().max() <= 1 + 1e-6
    # the internal part produces no net wrench
    Fi = res.internal
    assert np.allclose(Fi[0, :, :2] + Fi[1, :, :2], 0, rtol=0, atol=1e-9 * scale)
    ni = sum(r[i, :, 0] * Fi[i, :, 1] - r[i, :, 1] * Fi[i, :, 0] + Fi[i, :, 2] for i in (0, 1))
    assert np.allclose(ni, 0, rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("strategy", ["none", "optimal"])
def test_offset_grasps_pass_in_mujoco(strategy):
    """MuJoCo composes the grasp site (offset and rotated in the panel frame) itself."""
    sc = offset_scenario(501)
    res = plan(sc, strategy)
    sim = simulate(result_to_dict(res), SimSettings(feedback="none"))
    assert sim.passed, sim.checks
    assert sim.final_state["weld_residual_mm"] < 0.05
    dev = np.abs(sim.series["F_int_sim"] - sim.series["F_int_plan"]).max(axis=(1, 2))
    assert np.median(dev) < 1.0


def test_sampled_path_is_the_line_assumed_above(pb):
    sc = pb.scenario
    assert sc.path.kind == "line"
    ps = sample_in_plane(sc.path, np.array([0.0, 0.5, 1.0]))
    a, b = np.asarray(sc.path.waypoints)
    assert np.allclose(ps.X, [a, (a + b) / 2, b])
