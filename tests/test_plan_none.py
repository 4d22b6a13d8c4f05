"""The `none` plan: reference numbers, recomputed torques, toppra agreement."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import random_plans, variant
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from oracles import toppra_time, verscheure_time

from colift import InfeasibleProblemError, plan, scenario_from_dict
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.scenario import Planner
from colift.topp.rows import fix_eta


@pytest.fixture(scope="module")
def paper_plan(paper, paper_problem):
    return plan(paper, "none", problem=paper_problem)


def test_paper_reference_numbers(paper_plan):
    """design.md §6: T = 0.7330 s, mean MVCs 9.18 / 5.50, common 5.49 (1001 points).

    Where these numbers come from (design.md §6): an independent convex solve of the
    time-optimal problem (Verscheure et al. 2009) over Pinocchio-computed dynamics,
    not colift. ``test_none_matches_convex_solve_small_grid`` below repeats that
    method here (cvxpy + Clarabel, ``tests/oracles.py``) with η fixed to 0.
    """
    r = paper_plan
    assert r.status == "ok"
    assert r.traversal_time == pytest.approx(0.7330, rel=5e-3)
    assert r.mvc_robots["left"].mean() == pytest.approx(9.18, rel=1e-2)
    assert r.mvc_robots["right"].mean() == pytest.approx(5.50, rel=1e-2)
    assert r.mvc_common.mean() == pytest.approx(5.49, rel=1e-2)
    assert np.all(r.mvc_common <= np.minimum(r.mvc_robots["left"], r.mvc_robots["right"]) + 1e-9)


def test_profile_is_under_the_mvc_and_rest_to_rest(paper_plan, paper_problem):
    r = paper_plan
    assert r.sdot[0] == 0.0 and r.sdot[-1] == 0.0
    # under the MVC of an independent LP (scipy HiGHS, η = 0), not the planner's own
    # MVC (the forward pass clamps to that by construction)
    from scipy.optimize import linprog

    pb = paper_problem
    for i in range(0, pb.N, 50):
        M = np.column_stack([pb.a[i].ravel(), pb.b[i].ravel()])
        U, c = pb.limits.ravel(), pb.c[i].ravel()
        lp = linprog(
            [0.0, -1.0],
            A_ub=np.vstack([M, -M]),
            b_ub=np.concatenate([U - c, U + c]),
            bounds=[(None, None), (0.0, 1e4)],
            method="highs",
        )
        assert lp.status == 0
        assert r.sdot[i] ** 2 <= lp.x[1] * (1 + 1e-9) + 1e-12
    assert np.all(np.diff(r.t) > 0)
    assert np.isfinite(r.sddot).all() and r.sddot.shape == (r.s.shape[0] - 1,)
    # the times from the other outputs: on each interval s̈ is constant, so
    # Δt = (ṡ_{i+1} − ṡ_i) / s̈_i (and Δs / ṡ where s̈ = 0); t and T must agree with it
    dsd = np.diff(r.sdot)
    big = np.abs(r.sddot) > 1e-6
    dt = np.where(
        big, dsd / np.where(big, r.sddot, 1.0), np.diff(r.s) / np.maximum(r.sdot[1:], 1e-300)
    )
    assert np.allclose(np.diff(r.t), dt, rtol=1e-6, atol=1e-12)
    assert r.traversal_time == pytest.approx(dt.sum(), rel=1e-9)
    # and ṡ² follows s̈ along the grid: ṡ²_{i+1} = ṡ²_i + 2 Δ s̈_i
    assert np.allclose(np.diff(r.sdot**2), 2 * pb.delta * r.sddot, rtol=1e-9, atol=1e-9)


def test_recomputed_torques_within_limits_and_binding(paper_plan):
    use = paper_plan.torque_use()
    assert use.max() <= 1 + 1e-6
    # every interval has some joint at its limit or the profile sits on the boundary
    assert paper_plan.binding_joints()
    per_point = use.max(axis=(0, 2))
    assert np.mean(per_point > 1 - 1e-6) > 0.9


def test_switching_points_reported(paper_plan):
    kinds = {p.kind for p in paper_plan.switching}
    assert "accel_to_brake" in kinds
    sp = [p.s for p in paper_plan.switching if p.kind == "accel_to_brake"][0]
    # it is where s̈ changes sign
    i = int(round(sp * (paper_plan.s.shape[0] - 1)))
    assert paper_plan.sddot[i - 1] > 0 > paper_plan.sddot[i + 1]


def test_none_matches_convex_solve_small_grid(paper):
    """The reference numbers' own method (Verscheure et al. 2009: convex time-optimal
    solve, cvxpy + Clarabel) with η fixed to 0, at 61 points."""
    sc = paper.with_grid(61)
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb, check=False)  # the oracle's uniform grid
    T = verscheure_time(torque_box(pb), pb.s, eta_free=False)
    assert T == pytest.approx(res.traversal_time, rel=5e-3)


def test_matches_toppra_on_paper(paper_problem, paper_plan):
    rows = fix_eta(torque_box(paper_problem), None)
    T = toppra_time(rows, paper_problem.s)
    assert T == pytest.approx(paper_plan.traversal_time, rel=1e-3)


@given(seed=st.integers(0, 10_000))
@settings(max_examples=12)
def test_matches_toppra_on_random_scenarios(seed):
    out = random_plans(seed, ("none",), points=121)
    assume(out is not None and out[2]["none"].status == "ok")
    _, pb, r = out
    T = toppra_time(fix_eta(torque_box(pb), None), pb.s)
    assert T is not None
    assert T == pytest.approx(r["none"].traversal_time, rel=1e-3)
    assert r["none"].torque_use().max() <= 1 + 1e-6


def test_spline_path_plans(spline_scenario):
    res = plan(spline_scenario, "none", check=False)  # toppra's uniform grid
    assert res.status == "ok"
    assert res.torque_use().max() <= 1 + 1e-6
    pb = build_problem(spline_scenario)
    T = toppra_time(fix_eta(torque_box(pb), None), pb.s)
    assert T == pytest.approx(res.traversal_time, rel=1e-3)


def test_viscous_friction_is_conservative(paper):
    fr = (15.0, 10.0, 2.0)
    sc = dataclasses.replace(
        paper, robots=tuple(dataclasses.replace(r, friction=fr) for r in paper.robots)
    ).with_grid(301)
    res = plan(sc, "none")
    assert res.status == "ok"
    # torques recomputed with the true r·ṡ term stay within their limits
    assert res.torque_use().max() <= 1 + 1e-6
    base = plan(paper.with_grid(301), "none")
    assert res.traversal_time > base.traversal_time
    # each robot's own MVC: lowered by its friction, never capped by the other robot's
    for name, mvc in res.mvc_robots.items():
        assert np.all(mvc <= base.mvc_robots[name] + 1e-9)
        assert np.all(mvc >= res.mvc_common - 1e-9)
    faster = max(res.mvc_robots, key=lambda n: res.mvc_robots[n].mean())
    assert res.mvc_robots[faster].mean() > 1.5 * res.mvc_common.mean()


def test_start_and_end_speed(paper):
    sc = dataclasses.replace(paper.with_grid(301), planner=Planner(start_speed=1.0, end_speed=0.5))
    res = plan(sc, "none")
    assert res.status == "ok"
    assert res.sdot[0] == pytest.approx(1.0) and res.sdot[-1] == pytest.approx(0.5)
    pb = build_problem(sc)
    T = toppra_time(fix_eta(torque_box(pb), None), pb.s, 1.0, 0.25)
    assert T == pytest.approx(res.traversal_time, rel=1e-3)


def test_uncontrollable_start_is_infeasible_not_a_crash(paper):
    sc = dataclasses.replace(paper.with_grid(201), planner=Planner(start_speed=50.0))
    res = plan(sc, "none")
    assert res.status == "infeasible"
    assert res.s_fail == 0.0
    assert res.traversal_time is None
    assert "start speed" in res.message
    for arr in (res.sdot, res.sddot, res.t, res.mvc_common, res.torques, res.eta):
        assert np.isfinite(arr).all()


def test_weak_shoulder_is_infeasible_with_location(paper):
    """Right shoulder limit below its ζ = 0 static torque, but the panel is still holdable
    with an internal wrench: `none` reports where controllability is lost, never crashes."""
    sc = paper.with_grid(201)
    pb = build_problem(sc)
    lim = list(sc.robots[1].torque_limits)
    lim[0] = 0.95 * float(np.abs(pb.c[:, pb.index.joints(1)][:, 0]).max())
    weak = dataclasses.replace(sc.robots[1], torque_limits=tuple(lim))
    res = plan(dataclasses.replace(sc, robots=(sc.robots[0], weak)), "none")
    assert res.status == "infeasible"
    assert res.s_fail is not None and 0.5 < res.s_fail <= 1.0
    assert "controllability lost" in res.message
    assert res.traversal_time is None and np.isfinite(res.mvc_common).all()


def test_cannot_hold_panel_at_rest_is_an_error():
    d = variant(**{"object.mass": 400.0, "grid.points": 101})
    with pytest.raises(InfeasibleProblemError, match="cannot hold the panel at rest"):
        plan(scenario_from_dict(d), "none")


def test_cap_flags_unbounded_points():
    """A panel that only turns about the midpoint of its grasps: the common MVC can be
    unbounded nowhere, but a robot-free direction is flagged when it is."""
    d = variant(**{"grid.points": 101, "path.end": [1.2, 1.2, 0.0]})
    d["path"]["end"] = [1.2000001, 1.2, 0.0]
    res = plan(scenario_from_dict(d), "none")
    assert res.status == "ok"
    assert res.mvc_capped.any()
    assert res.mvc_common.max() <= 100.0 + 1e-9


def test_switching_points_of_a_profile_built_by_hand():
    """A hand-made profile on 9 points: ``s̈`` +, noise of 0.8e-6 s⁻² (below the absolute
    floor ``rel · 1 s⁻²``: no switch), −, + gives one switch of each kind where the sign
    changes; ``ṡ²`` on the MVC at points 2 and 4 (two contacts: point 3 lies between
    them, off it) and at 6–7, where only the speed cap bounds ṡ (no contact)."""
    from colift.topp.profile import Profile, switching_points

    s = np.linspace(0.0, 1.0, 9)
    u = np.array([2.0, 0.8e-6, -3.0, -3.0, 0.8e-6, 1.0, 1.0, -1.0])
    xmax = np.full(9, 4.0)
    x = np.array([0.0, 1.0, 4.0, 3.0, 4.0, 2.0, 4.0, 4.0, 0.0])
    capped = np.zeros(9, dtype=bool)
    capped[6:8] = True
    nan = np.full(9, np.nan)
    prof = Profile("ok", "", None, x, u, nan, nan, np.zeros(9), xmax, capped)
    got = [(p.s, p.kind) for p in switching_points(s, prof)]
    assert got == [
        (s[2], "accel_to_brake"),
        (s[2], "mvc_touch"),
        (s[4], "mvc_touch"),
        (s[5], "brake_to_accel"),
        (s[7], "accel_to_brake"),
    ]
    # a slow profile (|s̈| ≤ 0.5 s⁻²): the floor stays 1e-6 s⁻², so the noise is no switch
    slow = Profile("ok", "", None, x[:4] / 8, np.array([-0.5, 0.8e-6, -0.5]), nan[:4],
                   nan[:4], np.zeros(4), xmax[:4], capped[:4])
    assert [p.kind for p in switching_points(s[:4], slow)] == []


def test_friction_rows_are_safe_on_the_speed_range_and_exact_at_its_top(paper):
    """With viscous friction ``τ = τ_lin(u, x) + r √x``, the true limits on ``τ_lin`` are
    ``−U − r√x ≤ τ_lin ≤ U − r√x``; the linear rows on ``[0, X]`` must lie inside them at
    every ``x`` there (√x by its tangent at X above, its chord below) and meet them at
    ``x = X`` (by hand; both signs of ``r`` occur along the path)."""
    fr = (15.0, 10.0, 2.0)
    sc = dataclasses.replace(
        paper, robots=tuple(dataclasses.replace(r, friction=fr) for r in paper.robots)
    ).with_grid(61)
    pb = build_problem(sc)
    assert (pb.r > 0).any() and (pb.r < 0).any()
    X = np.linspace(0.5, 30.0, pb.N)
    box = torque_box(pb, X)
    U = box.rad0 * 0 + pb.limits[None, :]
    for f in (0.0, 0.1, 0.37, 0.5, 0.8, 1.0):
        x = (f * X)[:, None]
        lo = box.mid0 + box.mid1 * x - (box.rad0 + box.rad1 * x)
        hi = box.mid0 + box.mid1 * x + (box.rad0 + box.rad1 * x)
        true_lo, true_hi = -U - pb.r * np.sqrt(x), U - pb.r * np.sqrt(x)
        assert np.all(lo >= true_lo - 1e-9) and np.all(hi <= true_hi + 1e-9), f
        if f == 1.0:
            np.testing.assert_allclose(lo, true_lo, rtol=0, atol=1e-9)
            np.testing.assert_allclose(hi, true_hi, rtol=0, atol=1e-9)
