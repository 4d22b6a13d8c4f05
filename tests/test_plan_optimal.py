"""Strategy `optimal`: reference time, an independent convex solve, limits, properties."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import random_plans
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from oracles import mvc_lp, panel_wrench_line, verscheure_time

from colift import plan
from colift.planning.analysis import tradeoff
from colift.problem.boxes import limit_boxes, torque_box
from colift.problem.problem import build_problem
from colift.strategies.optimal import OptimalStrategy
from colift.topp.interval import x_interval
from colift.topp.rows import BoxRows


@pytest.fixture(scope="module")
def opt_plan(paper, paper_problem):
    # the collocation plan on the uniform grid: the reference numbers' and oracles' problem
    sc = paper.with_planner(discretization="collocation")
    return plan(sc, "optimal", problem=paper_problem, check=False)


def test_paper_reference_time(opt_plan):
    """design.md §6: exact optimal internal forces, no limits: 0.4776 s (1001 points).

    Source (design.md §6): an independent convex solve of the time-optimal problem
    (Verscheure et al. 2009) with the internal forces free, over Pinocchio-computed
    dynamics, not colift. The same method is run here by
    ``test_matches_convex_solve_on_paper_small_grid`` (cvxpy + Clarabel, 61 points).
    """
    assert opt_plan.status == "ok"
    assert opt_plan.traversal_time == pytest.approx(0.4776, rel=5e-3)


def _check_plan_invariants(res, pb):
    assert res.status == "ok"
    assert res.torque_use().max() <= 1 + 1e-6
    F = res.wrenches.transpose(1, 0, 2).reshape(pb.N, -1)
    # F₀ derived by hand for the straight path, not the code's own panel_wrench
    F0 = panel_wrench_line(pb.scenario, np.append(res.sddot, res.sddot_end), res.sdot**2)
    WF = np.einsum("nij,nj->ni", pb.grasp.W, F)
    assert np.allclose(WF, F0, rtol=1e-8, atol=1e-8 * np.abs(F0).max())
    # internal part lies in null(W) and is what the JSON reports
    assert np.allclose(
        np.einsum("nij,nj->ni", pb.grasp.W, res.internal.transpose(1, 0, 2).reshape(pb.N, -1)),
        0,
        rtol=0, atol=1e-8,
    )
    for name, chk in res.limit_checks.items():
        if chk["limit"] is not None:
            assert chk["satisfied"], name
            assert chk["peak"] <= chk["limit"] * (1 + 1e-6) + 1e-9


def test_optimal_plan_invariants(opt_plan, paper_problem):
    _check_plan_invariants(opt_plan, paper_problem)
    assert opt_plan.mvc_common.mean() > 2 * 5.49  # the common MVC more than doubles


def test_min_norm_eta_keeps_time_and_beats_a_vertex_choice(opt_plan, paper_problem):
    """η is chosen after the profile, so the time is the LP time; min ‖η‖ varies less
    along s than an arbitrary LP vertex (scipy HiGHS) at the same profile."""
    from scipy.optimize import linprog

    box = torque_box(paper_problem)
    u = np.append(opt_plan.sddot, opt_plan.sddot_end)
    x = opt_plan.sdot**2
    y = box.value(u, x, opt_plan.eta)
    lo, hi = box.bounds(x)
    tol = 1e-6 * np.abs(hi)
    assert np.all(y <= hi + tol) and np.all(y >= lo - tol)
    y0 = box.value(u, x, None)
    vertex = np.empty_like(opt_plan.eta)
    for i in range(paper_problem.N):
        A = box.D[i]
        # the vertex gets the same relative slack as min_norm_eta's rows (ETA_SLACK =
        # 1e-10 of max(|lo|, |hi|, 1)): the feasible set of η is a thin sliver at some
        # points, where a looser slack admits smaller norms (with 1e-9·|hi| a vertex of
        # norm 393.660 beside the min-norm 393.669 at point 253, HiGHS 1.16)
        sl = 1e-10 * np.maximum(np.maximum(np.abs(lo[i]), np.abs(hi[i])), 1.0)
        res = linprog(
            np.array([1.0, -1.0, 0.5]),
            A_ub=np.vstack([A, -A]),
            b_ub=np.concatenate([hi[i] - y0[i] + sl, y0[i] - lo[i] + sl]),
            bounds=[(None, None)] * 3,
            method="highs",
        )
        assert res.status == 0
        vertex[i] = res.x

    def tv(e):
        return np.abs(np.diff(e, axis=0)).sum()

    assert tv(opt_plan.eta) < tv(vertex)
    assert np.all(
        np.linalg.norm(opt_plan.eta, axis=1) <= np.linalg.norm(vertex, axis=1) * (1 + 1e-6) + 1e-4
    )


def test_mvc_is_the_lp_with_eta_free(paper_problem):
    """The projected MVC equals max ṡ² over (s̈, η) by an independent LP (scipy HiGHS)."""
    box = torque_box(paper_problem)
    rows = OptimalStrategy().stage_rows(paper_problem, box)
    _, xmax = x_interval(rows, 1e4)
    for i in range(0, paper_problem.N, 100):
        assert xmax[i] == pytest.approx(mvc_lp(box, i)[0], rel=1e-6, abs=1e-9)


def _cvx_box(pb):
    box = torque_box(pb)
    lim = limit_boxes(pb)
    return box if lim is None else BoxRows.stack(box, lim)


@pytest.mark.parametrize("disc", ["collocation", "interpolation"])
def test_matches_convex_solve_on_paper_small_grid(paper, disc):
    """Both discretisations against cvxpy/Clarabel with η free, written the same way
    (61 points, where they differ by 1 %: a swapped scheme fails)."""
    sc = paper.with_grid(61).with_planner(discretization=disc)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    assert res.extras["discretization"] == disc
    T = verscheure_time(_cvx_box(pb), pb.s, interpolation=disc == "interpolation")
    assert T == pytest.approx(res.traversal_time, rel=5e-3)


def _assert_matches_convex(seed, limit):
    out = random_plans(seed, ("optimal",), points=41, internal_force=limit)
    assume(out is not None and out[2]["optimal"].status == "ok")
    _, pb, res = out
    _check_plan_invariants(res["optimal"], pb)
    assert res["optimal"].extras["discretization"] == "interpolation"  # the default
    T = verscheure_time(_cvx_box(pb), pb.s, interpolation=True)
    assert T is not None
    assert T == pytest.approx(res["optimal"].traversal_time, rel=5e-3)


@given(seed=st.integers(0, 10_000))
@settings(max_examples=6)
def test_matches_convex_solve_on_random_scenarios(seed):
    _assert_matches_convex(seed, None)


@given(seed=st.integers(0, 10_000), limit=st.sampled_from([0.0, 20.0, 60.0, 150.0]))
@settings(max_examples=6)
def test_matches_convex_solve_with_internal_force_limits(seed, limit):
    _assert_matches_convex(seed, limit)


@given(seed=st.integers(0, 10_000))
@settings(max_examples=10)
def test_optimal_never_slower_than_none(seed):
    out = random_plans(seed, ("none", "optimal"))
    assume(out is not None)
    r = out[2]
    assert r["optimal"].status == "ok"  # holdable at rest => optimal always finds a plan
    if r["none"].status == "ok":
        assert r["optimal"].traversal_time <= r["none"].traversal_time * (1 + 1e-9)


def test_time_falls_monotonically_with_internal_force_limit(paper):
    pts = tradeoff(paper.with_grid(201), [0.0, 25.0, 50.0, 100.0, 200.0, float("inf")])
    T = [p.traversal_time for p in pts]
    assert all(p.status == "ok" for p in pts)
    assert all(a >= b * (1 - 1e-9) for a, b in zip(T, T[1:], strict=False))
    assert T[0] > T[-1]
    for p in pts[:-1]:
        assert p.peak_internal_force <= p.internal_force * (1 + 1e-6) + 1e-9


def test_all_limits_enforced_and_none_only_checks(paper):
    sc = paper.with_grid(101).with_limits(
        internal_force=100.0, internal_moment=100.0, grasp_force=400.0, grasp_moment=200.0
    )
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    _check_plan_invariants(res, pb)
    assert all(c["enforced"] for c in res.limit_checks.values())
    r_none = plan(sc, "none", problem=pb, check=False)
    assert not any(c["enforced"] for c in r_none.limit_checks.values())
    # `none` carries its pseudo-inverse share: grasp force exceeds 400 N at its peak?
    assert r_none.limit_checks["grasp_force"]["peak"] == pytest.approx(
        float(np.abs(r_none.wrenches[:, :, :2]).max())
    )


@given(seed=st.integers(0, 10_000), limit=st.sampled_from([10.0, 80.0, 300.0]))
@settings(max_examples=6)
def test_pruned_rows_give_the_same_profile(seed, limit):
    """The envelope pruning used for wide rows changes nothing in the reachability."""
    from colift.topp.eliminate import eliminate_eta
    from colift.topp.interval import prune
    from colift.topp.reachability import reachability

    out = random_plans(seed, (), points=81, internal_force=limit)
    assume(out is not None)
    sc, pb, _ = out
    sc = sc.with_limits(internal_moment=limit, grasp_force=4 * limit + 200.0)
    rows = eliminate_eta(_cvx_box(dataclasses.replace(pb, scenario=sc)))
    iv = x_interval(rows, 1e4)
    full = reachability(rows, pb.s, x_cap=1e4, interval=iv)
    small = prune(rows, iv)
    assert small.m < rows.m
    pruned = reachability(small, pb.s, x_cap=1e4, interval=iv)
    assert full.status == pruned.status
    if full.status == "ok":
        assert np.allclose(full.x, pruned.x, rtol=1e-9, atol=1e-12)
        assert np.allclose(full.u, pruned.u, rtol=1e-9, atol=1e-9)
    lo1, hi1 = x_interval(small, 1e4)
    ok = iv[0] <= iv[1]
    assert np.allclose(hi1[ok], iv[1][ok], rtol=1e-9)


@pytest.mark.parametrize("strategy", ["optimal", "fuzzy"])
def test_strategies_with_viscous_friction_respect_the_limits(strategy):
    """asym has viscous friction: the conservative rows keep the true torques in bounds."""
    from colift import load_scenario

    sc = load_scenario("asym").with_grid(301)
    assert any(any(f > 0 for f in r.friction) for r in sc.robots)
    res = plan(sc, strategy)
    none = plan(sc, "none")
    assert res.status == "ok"
    assert res.torque_use().max() <= 1 + 1e-6  # recomputed with the true r·ṡ term
    assert res.torque_use().max() > 0.99  # and the plan still uses the torque it has
    if strategy == "optimal":
        assert res.traversal_time <= none.traversal_time * (1 + 1e-9)


def test_batched_min_norm_eta_is_daqp_at_every_point(paper_problem, monkeypatch):
    """The working sets certified in batches give the η that daqp finds when it solves
    the QP at every single point (optimal's profile on paper, with a limit)."""
    from colift.strategies import optimal as opt_mod

    sc = paper_problem.scenario.with_limits(internal_force=50.0)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    box = opt_mod.full_box(pb, torque_box(pb))
    u, x = np.append(res.sddot, res.sddot_end), res.sdot**2
    fast, viol, _ = opt_mod.min_norm_eta(box, u, x)
    monkeypatch.setattr(opt_mod, "PROBE_STRIDE", 1)
    slow, _, _ = opt_mod.min_norm_eta(box, u, x)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-6 * np.abs(slow).max())
    assert viol < 1e-9
    assert np.abs(slow).max() > 1.0  # internal forces that matter


def test_certify_rejects_wrong_working_sets():
    """min ‖η‖ s.t. −1 ≤ η₁ ≤ 2, 0.5 ≤ η₂ ≤ 3 has optimum (0, 0.5), η₂'s lower bound
    active. Refused: η₁ also at −1 (feasible, multiplier of the wrong sign: a missing
    dual test accepts it), η₁ at 2 alone (violates η₂ ≥ 0.5: a missing primal test
    accepts it), η₂ at 3 (feasible, wrong sign)."""
    from colift.strategies.optimal import _certify

    D = np.array([[[1.0, 0.0], [0.0, 1.0]]] * 4)
    bl = np.array([[-1.0, 0.5]] * 4)
    bu = np.array([[2.0, 3.0]] * 4)
    side = np.array([[0, -1], [-1, -1], [1, 0], [0, 1]], dtype=np.int8)
    ok, eta = _certify(D, bl, bu, side, np.ones(4))
    assert ok.tolist() == [True, False, False, False]
    np.testing.assert_allclose(eta[0], [0.0, 0.5])
