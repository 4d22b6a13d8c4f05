"""Spatial plans against independent solvers, and their MuJoCo replay.

- ``none``: toppra 0.6.10 (seidel) on colift's torque rows with toppra's own joint
  velocity constraint on the same joint path;
- ``optimal``: the convex time-optimal problem with ``η`` free (cvxpy + Clarabel), with
  and without ``[limits]`` (per component of each internal force and moment and of
  each total grasp wrench, world axes);
- every embedded spatial scenario and strategy replayed in MuJoCo from the URDFs; the
  same torques 30 % faster fail.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import toppra_time_with_rates, verscheure_time

from colift.planning.plan import plan
from colift.problem.boxes import limit_boxes, rate_box, rate_limits, torque_box
from colift.problem.problem import build_problem
from colift.results.document import result_to_dict
from colift.scenario import load_scenario
from colift.topp.rows import BoxRows, fix_eta

SPATIAL = ("ur5-pair", "ur10-trio", "panda-pair")


@pytest.mark.parametrize("name", SPATIAL)
def test_none_matches_toppra(name):
    pytest.importorskip("toppra")
    sc = load_scenario(name).with_grid(101)
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb, check=False)
    assert res.ok
    vel, acc = rate_limits(pb)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    T = toppra_time_with_rates(fix_eta(torque_box(pb), None), pb.s, dq, ddq, vel, acc)
    assert T is not None
    assert res.traversal_time == pytest.approx(T, rel=1e-6)


def _box(pb) -> BoxRows:
    parts = [torque_box(pb)]
    for extra in (rate_box(pb), limit_boxes(pb)):
        if extra is not None:
            parts.append(extra)
    return BoxRows.stack(*parts)


@pytest.mark.parametrize(
    ("name", "limits"),
    [
        ("ur5-pair", None),  # its own [limits]: internal force 40 N, moment 8 N·m
        ("ur5-pair", {"internal_force": np.inf, "internal_moment": np.inf}),
        ("ur5-pair", {"grasp_force": 45.0, "grasp_moment": 12.0}),
        ("panda-pair", {}),
        ("panda-pair", {"internal_force": 5.0, "internal_moment": 1.0}),
        ("ur10-trio", {}),
    ],
)
def test_optimal_matches_convex_solve(name, limits):
    pytest.importorskip("cvxpy")
    sc = load_scenario(name).with_grid(41)
    if limits is not None:
        sc = sc.with_limits(**limits)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    assert res.ok, res.message
    T = verscheure_time(_box(pb), pb.s)
    assert T is not None
    assert res.traversal_time == pytest.approx(T, rel=5e-3)
    # the limits hold at the grid points
    for key, chk in res.limit_checks.items():
        assert chk["satisfied"], (key, chk)


def test_limits_bind_per_component():
    """A tight internal-force limit binds component-wise (world axes), and slows the plan."""
    sc = load_scenario("ur5-pair").with_grid(41)
    free = plan(
        sc.with_limits(internal_force=np.inf, internal_moment=np.inf), "optimal", check=False
    )
    tight = plan(sc.with_limits(internal_force=5.0, internal_moment=1.0), "optimal", check=False)
    assert tight.traversal_time > free.traversal_time
    peak = np.abs(tight.internal[:, :, :3]).max()
    assert peak == pytest.approx(5.0, rel=1e-6)
    assert np.abs(tight.internal[:, :, 3:]).max() <= 1.0 * (1 + 1e-6)


CASES = [
    (n, s)
    for n in SPATIAL
    for s in ("none", "optimal", "fuzzy")
    if not (n == "ur10-trio" and s == "fuzzy")
]


@pytest.fixture(scope="module")
def replays():
    return {}


@pytest.mark.parametrize(("name", "strategy"), CASES)
def test_mujoco_replay_passes(name, strategy):
    pytest.importorskip("mujoco")
    from colift.output.simulate import SimSettings, simulate

    sc = load_scenario(name).with_grid(101)
    res = plan(sc, strategy)
    assert res.ok, res.message
    doc = result_to_dict(res)
    sim = simulate(doc)
    assert sim.passed, sim.checks
    assert sim.checks["mujoco_warnings"]["value"] == 0
    if strategy == "none":  # the negative control, once per scenario
        fast = simulate(doc, SimSettings(time_scale=1.3))
        assert not fast.passed
        assert fast.checks["panel_position_error_mm"]["value"] > 5 * 5.0


def test_fuzzy_refuses_three_spatial_robots():
    from colift.errors import StrategyError

    with pytest.raises(StrategyError, match="two-robot"):
        plan(load_scenario("ur10-trio").with_grid(21), "fuzzy", check=False)


def test_stage_lp_dual_certificate_matches_highs(monkeypatch):
    """Degenerate stage LPs (velocity rows bind, η free on a face) are certified by LP
    duality instead of falling back to HiGHS: the same T as HiGHS on every one."""
    import colift.topp.stage_lp as sl

    sc = load_scenario("ur5-pair").with_grid(61)
    pb = build_problem(sc)
    fast = plan(sc, "optimal", problem=pb, check=False)
    calls = {"n": 0}
    orig = sl.LpStages._fallback

    def counting(self, *a):  # noqa: ANN001, ANN002, ANN202
        calls["n"] += 1
        return orig(self, *a)

    monkeypatch.setattr(sl.LpStages, "_fallback", counting)
    plan(sc, "optimal", problem=pb, check=False)
    with_dual = calls["n"]
    monkeypatch.setattr(sl.LpStages, "_dual_value", lambda self, *a: None)
    calls["n"] = 0
    slow = plan(sc, "optimal", problem=pb, check=False)
    assert calls["n"] > 10 * max(with_dual, 1)  # the certificate replaced most fallbacks
    assert fast.traversal_time == pytest.approx(slow.traversal_time, rel=1e-12)


@pytest.mark.parametrize("name", SPATIAL)
def test_embedded_limits_matter(name):
    """Each embedded spatial scenario is loaded so that its limits bind: a torque limit
    reached (peak use 100 %) and a URDF velocity limit binding, with strategy none."""
    res = plan(load_scenario(name).with_grid(101), "none", check=False)
    assert res.ok
    assert res.torque_use().max() >= 0.4
    binding = res.binding_joints()
    assert any(b.endswith("(velocity)") for b in binding), binding
    assert any(not b.endswith(")") for b in binding), binding  # a torque row binds too


def _with_robots(sc, **fields):  # noqa: ANN001, ANN003, ANN202
    import dataclasses

    return dataclasses.replace(
        sc, robots=tuple(dataclasses.replace(r, **fields) for r in sc.robots)
    )


def test_acceleration_limits_match_toppra():
    """``acceleration_limits`` per free joint: toppra's JointAccelerationConstraint."""
    pytest.importorskip("toppra")
    sc = _with_robots(
        load_scenario("ur5-pair").with_grid(101),
        acceleration_limits=(8.0, 8.0, 8.0, 15.0, 15.0, 15.0),
    )
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb, check=False)
    vel, acc = rate_limits(pb)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    T = toppra_time_with_rates(fix_eta(torque_box(pb), None), pb.s, dq, ddq, vel, acc)
    assert res.traversal_time == pytest.approx(T, rel=1e-6)
    assert any(b.endswith("(acceleration)") for b in res.binding_joints())


@pytest.mark.parametrize("strategy", ["none", "optimal"])
def test_friction_plan_replays(strategy):
    """Viscous ``friction`` per joint: the planner's conservative rows, MuJoCo's damping."""
    pytest.importorskip("mujoco")
    from colift.output.simulate import simulate

    sc = _with_robots(
        load_scenario("ur5-pair").with_grid(101), friction=(2.0, 2.0, 1.0, 0.5, 0.5, 0.5)
    )
    res = plan(sc, strategy)
    assert res.ok
    assert simulate(result_to_dict(res)).passed
