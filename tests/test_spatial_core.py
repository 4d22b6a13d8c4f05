"""Spatial (URDF) robots through the core: scenario, geometry, plan (design.md §8)."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from colift.errors import ScenarioError
from colift.planning.plan import plan
from colift.problem.problem import build_problem
from colift.scenario import load_scenario, scenario_from_dict, scenario_to_toml

DATA = Path(__file__).parent / "data"
REF = json.loads((DATA / "ur5-demo.ref.json").read_text())


@pytest.fixture(scope="module")
def demo():
    return load_scenario(DATA / "ur5-demo.toml")


def test_demo_is_spatial(demo):
    assert demo.kind.name == "spatial"
    ix = demo.index
    assert (ix.w, ix.dofs, ix.k) == (6, (6, 6), 6)
    assert ix.labels[0] == "left.shoulder_pan_joint"
    # the URDF's limits are the defaults
    assert demo.robots[0].torque_limits == (150.0, 150.0, 150.0, 28.0, 28.0, 28.0)
    assert demo.robots[0].velocity_limits == (3.15, 3.15, 3.15, 3.2, 3.2, 3.2)


def test_toml_round_trip(demo):
    text = scenario_to_toml(demo)
    back = scenario_from_dict(tomllib.loads(text))
    assert back == demo
    assert scenario_to_toml(back) == text


def test_none_matches_reference(demo):
    res = plan(demo, "none", check=False)
    assert res.ok
    assert res.traversal_time == pytest.approx(0.285092, abs=1e-4)
    assert res.torques.shape == (2, demo.grid_points, 6)
    assert res.wrenches.shape == (2, demo.grid_points, 6)


def test_optimal_matches_reference(demo):
    res = plan(demo, "optimal", check=False)
    assert res.ok
    assert res.traversal_time == pytest.approx(0.273197, abs=1e-4)


def test_ik_between_grid_points_stays_on_branch(demo):
    """Problems built at arbitrary s (the check's points) continue the IK from q_init
    along the path: the same q as on the grid, not another branch."""
    pb = build_problem(demo)
    mid = build_problem(demo, np.array([0.4, 0.40001, 0.9]))
    for jp, jq in zip(pb.joints, mid.joints, strict=True):
        k = int(np.argmin(np.abs(pb.s - 0.4)))
        np.testing.assert_allclose(jq.q[0], jp.q[k], rtol=0, atol=1e-9)
        k = int(np.argmin(np.abs(pb.s - 0.9)))
        np.testing.assert_allclose(jq.q[2], jp.q[k], rtol=0, atol=1e-9)


def test_reference_left_arm_at_half(demo):
    """q, q′, q″ and the torque coefficients at s = 0.5 through the core's Problem."""
    ref = REF["at_s_0.5"]
    pb = build_problem(demo, np.array([0.5]))
    jp = pb.joints[0]
    np.testing.assert_allclose(jp.q[0], ref["q_left"], rtol=0, atol=2e-6)
    np.testing.assert_allclose(jp.dq[0], ref["dq_ds_left"], rtol=0, atol=2e-6)
    np.testing.assert_allclose(jp.ddq[0], ref["d2q_ds2_left"], rtol=0, atol=2e-6)
    tau = ref["left torques with the pseudo-inverse share: tau = a sddot + b sdot^2 + c"]
    sl = pb.index.joints(0)
    for key, arr in (("a", pb.a), ("b", pb.b), ("c", pb.c)):
        np.testing.assert_allclose(
            arr[0, sl], tau[key], rtol=0, atol=2e-5 * max(1, np.abs(tau[key]).max())
        )


def test_peak_torque_use_matches_reference(demo):
    """The reference's peak over the stages 0 … N − 2 (each with its interval's s̈)."""
    res = plan(demo, "none", check=False)
    use = res.torque_use()[:, :-1].max(axis=1)  # torques recomputed by fresh RNEA
    for i, name in enumerate(("left", "right")):
        np.testing.assert_allclose(
            use[i], REF["peak_torque_use_none_per_joint"][name], rtol=0, atol=2e-4
        )


def test_mixing_planar_and_spatial_is_an_error(demo):
    planar = tomllib.loads(scenario_to_toml(load_scenario("paper")))
    spatial = tomllib.loads(scenario_to_toml(demo))
    mixed = dict(spatial)
    mixed["robots"] = [spatial["robots"][0], planar["robots"][1]]
    with pytest.raises(ScenarioError, match="mixing planar"):
        scenario_from_dict(mixed)


def test_cli_plan_export_simulate_round_trip(demo, tmp_path, monkeypatch):
    """A spatial result replays from another directory: the scenario_toml it embeds
    names its robots by model (or absolute URDF path)."""
    from colift.output.export import sample_plan
    from colift.output.simulate import SimSettings, simulate
    from colift.results.document import read_result, result_to_dict, write_json

    res = plan(demo, "none")
    out = tmp_path / "r.json"
    write_json(out, result_to_dict(res))
    monkeypatch.chdir(tmp_path.parent)
    doc = read_result(out)
    traj = sample_plan(doc, 500.0)
    assert traj.q.shape[2] == 6 and traj.panel.shape[1] == 7
    np.testing.assert_allclose(np.linalg.norm(traj.panel[:, 3:], axis=1), 1.0, rtol=0, atol=1e-12)
    sim = simulate(doc)
    assert sim.passed, sim.checks
    # the negative control: the same torques 30 % faster must fail
    fast = simulate(doc, SimSettings(time_scale=1.3))
    assert not fast.passed
    assert not fast.checks["panel_position_error_mm"]["ok"]


def test_fuzzy_spatial_refuses_vertical_variant(demo):
    import dataclasses

    from colift.errors import StrategyError
    from colift.scenario import FuzzyParams

    sc = dataclasses.replace(demo, fuzzy=FuzzyParams(elements=(2, 8)))
    with pytest.raises(StrategyError, match="planar"):
        plan(sc, "fuzzy", check=False)


def test_figures_of_a_spatial_plan(demo):
    """Six joints per robot, six wrench components, URDF joint names in the titles."""
    from colift.output.plot import compare_figures, figures_for

    doc = __import__("colift.results.document", fromlist=["x"]).result_to_dict(
        plan(demo.with_grid(41), "none", check=False)
    )
    figs = figures_for(doc)
    tor = [ax for ax in figs["torques"].axes if ax.get_visible()]
    assert len(tor) == 12
    assert any("shoulder_lift_joint" in ax.get_title() for ax in tor)
    wr = figs["wrenches"].axes
    assert len(wr) == 12
    assert {ax.get_title() for ax in wr} >= {"internal wrench: nz", "grasp wrench: fz"}
    bars = compare_figures({"none": doc})["compare_torque_use"].axes[0]
    assert len(bars.get_xticklabels()) == 12


def test_animation_of_a_spatial_plan(demo):
    """A 3-D GIF: the arms through Pinocchio's joint origins, the panel as its box."""
    from PIL import Image

    from colift.output.animate import animation_gif
    from colift.results.document import result_to_dict

    doc = result_to_dict(plan(demo.with_grid(41), "none", check=False))
    gif = animation_gif(doc, fps=5.0, hold=0.2, slow=1.0)  # real time: frames every 0.2 s
    import io

    im = Image.open(io.BytesIO(gif))
    assert im.n_frames == len(np.arange(0.0, doc["traversal_time"] + 0.2 + 1e-12, 0.2))


def test_relative_urdf_is_read_next_to_the_scenario_and_stored_absolute(tmp_path, monkeypatch):
    """``urdf`` relative to the scenario file; the result's scenario_toml names it
    absolutely, so the result replays from any directory."""
    import shutil

    from colift.results.document import result_to_dict, scenario_of
    from colift.robots.spatial.robot import model_path

    sub = tmp_path / "cell"
    sub.mkdir()
    shutil.copy(model_path("ur5"), sub / "arm.urdf")
    text = (DATA / "ur5-demo.toml").read_text().replace('model = "ur5"', 'urdf = "arm.urdf"')
    (sub / "scen.toml").write_text(text)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    sc = load_scenario("../cell/scen.toml")
    assert all(r.urdf == str((sub / "arm.urdf").resolve()) for r in sc.robots)
    doc = result_to_dict(plan(sc.with_grid(21), "none", check=False))
    monkeypatch.chdir(tmp_path)
    back = scenario_of(doc)
    assert back.robots == sc.robots
    ref = plan(load_scenario(DATA / "ur5-demo.toml").with_grid(21), "none", check=False)
    assert doc["traversal_time"] == pytest.approx(ref.traversal_time, rel=1e-12)


def test_continuation_grid_covers_any_points_from_zero():
    from colift.robots.spatial.kind import IK_MAX_STEP, _continuation_grid

    s = np.array([0.9, 0.35, 0.3500001, 0.35])
    aux, pick = _continuation_grid(s)
    assert aux[0] == 0.0 and np.all(np.diff(aux) > 0)
    assert np.diff(aux).max() <= IK_MAX_STEP * (1 + 1e-12)
    np.testing.assert_array_equal(aux[pick], s)
    grid = np.linspace(0.0, 1.0, 201)  # a plan's own grid: nothing added
    aux, pick = _continuation_grid(grid)
    np.testing.assert_array_equal(aux, grid)


def test_near_seeds_give_the_continuation_kinematics(demo):
    """build_problem(..., near=grid geometry) seeds the IK from the grid's joint path:
    the same q, q′, q″, J and torque coefficients as the continuation from q_init (to the
    IK tolerance), with no Newton step on a fine grid."""
    from colift.planning.continuous import interval_points

    pb = build_problem(demo.with_grid(201))
    sq, _, _ = interval_points(pb.s, 2)
    sq = np.concatenate([sq[:40], sq[-40:], pb.s[[0, 100, 200]]])
    sq.sort()
    slow = build_problem(demo, sq, arms=pb.arms)
    fast = build_problem(demo, sq, arms=pb.arms, near=pb.geometry)
    for js, jf in zip(slow.joints, fast.joints, strict=True):
        assert jf.iterations.max() == 0
        np.testing.assert_allclose(jf.q, js.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(jf.dq, js.dq, rtol=0, atol=1e-8)
        np.testing.assert_allclose(jf.ddq, js.ddq, rtol=0, atol=1e-7)
        np.testing.assert_allclose(jf.J, js.J, rtol=0, atol=1e-9)
    for f in ("a", "b", "c"):
        scale = np.abs(getattr(slow, f)).max()
        np.testing.assert_allclose(getattr(fast, f), getattr(slow, f), rtol=0, atol=1e-8 * scale)
    np.testing.assert_allclose(fast.grasp.P, slow.grasp.P, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.grasp.Wpinv, slow.grasp.Wpinv, rtol=0, atol=1e-12)
    # a whole problem with near: the null basis too (a problem one may plan on)
    np.testing.assert_allclose(
        np.einsum("nij,njk->nik", fast.grasp.W, fast.grasp.B), 0.0, rtol=0, atol=1e-12
    )
    # the check's points (build_points): the same kinematics and grasp map, no basis
    from colift.problem.points import build_points

    pts = build_points(pb, sq)
    for jf, jp in zip(fast.joints, pts.joints, strict=True):
        np.testing.assert_array_equal(jp.q, jf.q)
    np.testing.assert_allclose(pts.W, slow.grasp.W, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pts.Wpinv, slow.grasp.Wpinv, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pts.wrench.at(sq * 0 + 1.0, sq), slow.wrench.at(sq * 0 + 1.0, sq))


def test_near_too_coarse_falls_back_to_the_continuation(demo):
    """A point farther than IK_MAX_STEP from near's grid is continued from q_init, as
    without near (same answer bit for bit)."""
    coarse = build_problem(demo.with_grid(11))  # steps of 0.1
    s = np.array([0.05, 0.31, 0.9])
    a = build_problem(demo, s, arms=coarse.arms)
    b = build_problem(demo, s, arms=coarse.arms, near=coarse.geometry)
    for ja, jb in zip(a.joints, b.joints, strict=True):
        assert np.array_equal(ja.q, jb.q) and np.array_equal(ja.ddq, jb.ddq)
