"""The motion between grid points: the continuous-time check and refinement (issue 9 §1).

Oracles: a numeric IK written here (least squares on forward kinematics, not colift's
closed form), ``q′``/``q″`` by finite differences of it, Pinocchio's RNEA on those
joint trajectories, the panel wrench and ``W⁺`` derived here from Newton–Euler and
``numpy.linalg.pinv``; a check ten times denser than the default; toppra on a
non-uniform grid.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import variant
from oracles import toppra_time
from scipy.optimize import least_squares

from colift import load_scenario, native, plan, scenario_from_dict
from colift.cli import main
from colift.core.dynamics import inverse_dynamics
from colift.planning.continuous import dense_check, interval_points, motion_at, refine_grid
from colift.problem.boxes import torque_box
from colift.problem.points import build_points
from colift.problem.problem import build_problem
from colift.robots.planar.model import make_arm
from colift.scenario import scenario_to_toml
from colift.topp.rows import fix_eta

TOL = 1e-3


def stretch_dict() -> dict:
    """What the embedded `stretch` scenario claims, built here from the paper cell.

    The panel COM stays at distance 2.25 − 1e-6 m from the left base, on its 45° ray;
    the panel turns through −135° ± 0.3 rad, so the left wrist (0.75 m behind the COM
    along the panel) is farthest from the base, at 3 m − 1 µm = L1 + L2 − 1 µm, at
    s = 0.5.
    """
    d = variant()
    d["name"] = "stretch"
    r = 2.25 - 1e-6
    px = py = r * np.cos(np.pi / 4)
    th = np.pi / 4 - np.pi
    d["path"] = {"kind": "line", "start": [px, py, th - 0.3], "end": [px, py, th + 0.3]}
    # as the embedded file: its arms pass through each other in the plane (a planner
    # stress test, not a cell), so its clearance is not checked
    d.setdefault("planner", {})["collision_check"] = False
    return d


def test_embedded_stretch_is_the_scenario_derived_here():
    emb, own = load_scenario("stretch"), scenario_from_dict(stretch_dict())
    np.testing.assert_allclose(emb.path.waypoints, own.path.waypoints, rtol=0, atol=1e-15)
    assert emb.robots == own.robots and emb.mass == own.mass
    assert emb.planner.collision_check is own.planner.collision_check is False


@pytest.fixture(scope="module")
def stretch():
    return scenario_from_dict(stretch_dict())


def test_stretch_scenario_passes_within_a_micrometre_of_full_stretch(stretch):
    pb = build_problem(stretch.with_grid(2001))
    rob = stretch.robots[0]
    wrist = pb.joints[0].X[:, :2] - rob.link_lengths[2] * np.column_stack(
        [np.cos(pb.joints[0].X[:, 2]), np.sin(pb.joints[0].X[:, 2])]
    )
    dist = np.hypot(*(wrist - np.asarray(rob.base)).T)
    assert np.argmax(dist) == 1000  # s = 0.5
    assert sum(rob.link_lengths[:2]) - dist.max() == pytest.approx(1e-6, abs=1e-9)


# ------------------------------------------------------------------ independent oracle


def _fk_tool(robot, q):
    """Tool pose (x, y, φ) of a planar 3R arm, written here."""
    L = np.asarray(robot.link_lengths)
    phi = np.cumsum(q)
    return np.array(
        [
            robot.base[0] + np.sum(L * np.cos(phi)),
            robot.base[1] + np.sum(L * np.sin(phi)),
            phi[-1],
        ]
    )


def _tool_target(robot, panel):
    c, s = np.cos(panel[2]), np.sin(panel[2])
    px, py = robot.grasp
    return np.array(
        [panel[0] + c * px - s * py, panel[1] + s * px + c * py, panel[2] + robot.grasp_angle]
    )


def _ik_numeric(robot, panel, seed):
    """Least squares on the forward kinematics, then Newton steps to machine precision."""
    target = _tool_target(robot, panel)
    q = least_squares(lambda q: _fk_tool(robot, q) - target, seed, xtol=1e-15, ftol=1e-15).x
    for _ in range(4):
        J = np.column_stack(
            [(_fk_tool(robot, q + e) - _fk_tool(robot, q - e)) / 2e-7 for e in np.eye(3) * 1e-7]
        )
        q = q - np.linalg.solve(J, _fk_tool(robot, q) - target)
    return q


def _panel(sc, s):
    a, b = (np.asarray(w) for w in sc.path.waypoints)
    return a + s * (b - a)  # the scenarios used here are lines


def _oracle_torques(sc, res, s_q, k, seeds):
    """τ at path point ``s_q`` of interval ``k`` from first principles."""
    u = res.sddot[k]
    x = res.sdot[k] ** 2 + 2 * u * (s_q - res.s[k])
    sd = np.sqrt(x)
    h = 1e-3 if abs(s_q - 0.5) > 0.05 else 2e-5  # near full stretch q(s) bends sharply
    # panel and its s-derivatives (a line: X″ = 0)
    P = _panel(sc, s_q)
    dP = _panel(sc, 1.0) - _panel(sc, 0.0)
    acc = dP * u  # X′s̈ + X″ṡ²
    F0 = np.array([sc.mass * acc[0], sc.mass * (acc[1] + sc.gravity), sc.inertia * acc[2]])
    W = np.zeros((3, 6))
    for i, rob in enumerate(sc.robots):
        c, s = np.cos(P[2]), np.sin(P[2])
        rx, ry = c * rob.grasp[0] - s * rob.grasp[1], s * rob.grasp[0] + c * rob.grasp[1]
        W[:, 3 * i : 3 * i + 3] = [[1, 0, 0], [0, 1, 0], [-ry, rx, 1]]
    F = np.linalg.pinv(W) @ F0  # strategy none: no internal wrench
    out = []
    for i, rob in enumerate(sc.robots):
        q = _ik_numeric(rob, P, seeds[i])
        # five-point stencils in s
        qs = [_ik_numeric(rob, _panel(sc, s_q + j * h), q) for j in (-2, -1, 1, 2)]
        dq = (qs[0] - 8 * qs[1] + 8 * qs[2] - qs[3]) / (12 * h)
        ddq = (-qs[0] + 16 * qs[1] - 30 * q + 16 * qs[2] - qs[3]) / (12 * h * h)
        J = np.empty((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-7
            J[:, j] = (_fk_tool(rob, q + e) - _fk_tool(rob, q - e)) / 2e-7
        arm = make_arm(rob, sc.gravity)
        tau = inverse_dynamics(arm, q[None], (dq * sd)[None], (dq * u + ddq * x)[None])[0]
        out.append(tau + J.T @ F[3 * i : 3 * i + 3])
    return np.array(out)


@pytest.mark.parametrize("name", ["paper", "stretch"])
def test_motion_between_nodes_matches_first_principles(name, stretch):
    sc = (load_scenario("paper") if name == "paper" else stretch).with_grid(201)
    res = plan(sc, "none", check=False)
    pb = build_problem(sc)
    ks = np.array([3, 57, 100, 150, 196])
    f = np.array([0.5, 0.3, 0.5, 0.7, 0.5])
    s_q = res.s[ks] + f * (res.s[ks + 1] - res.s[ks])
    n = len(sc.robots)
    F_lo = res.internal.transpose(1, 0, 2).reshape(pb.N, 3 * n)[:-1]
    F_hi = res.internal_end.transpose(1, 0, 2).reshape(pb.N - 1, 3 * n)
    mo = motion_at(build_points(pb, s_q), ks, f, res.s, res.sddot, res.sdot**2, F_lo, F_hi)
    for j, k in enumerate(ks):
        want = _oracle_torques(sc, res, s_q[j], k, [res.q[i, k] for i in range(n)])
        np.testing.assert_allclose(mo.torques[:, j], want, rtol=2e-5, atol=2e-3)
        # ṡ² is linear in s inside the interval, s̈ the interval's own
        assert mo.sdot[j] ** 2 == pytest.approx(
            (1 - f[j]) * res.sdot[k] ** 2 + f[j] * res.sdot[k + 1] ** 2, rel=1e-9, abs=1e-12
        )
        assert mo.sddot[j] == res.sddot[k]


def test_internal_wrench_between_nodes_is_interpolated_and_internal():
    """optimal: F_int inside an interval lies in null(W(s)) and joins its two end values."""
    sc = load_scenario("paper").with_grid(101)
    res = plan(sc, "optimal", refine=False)
    pb = build_problem(sc)
    n = 2
    F_lo = res.internal.transpose(1, 0, 2).reshape(pb.N, 3 * n)[:-1]
    F_hi = res.internal_end.transpose(1, 0, 2).reshape(pb.N - 1, 3 * n)
    s_q, k_q, f_q = interval_points(pb.s, 3)
    pbq = build_problem(sc, s_q)
    mo = motion_at(build_points(pb, s_q), k_q, f_q, pb.s, res.sddot, res.sdot**2, F_lo, F_hi)
    F_int = mo.internal.transpose(1, 0, 2).reshape(-1, 3 * n)
    np.testing.assert_allclose(np.einsum("mij,mj->mi", pbq.grasp.W, F_int), 0.0, rtol=0, atol=1e-8)
    # at f → 0 and f → 1 the interpolation meets the node value and the end value
    for f, want in ((1e-9, F_lo), (1 - 1e-9, F_hi)):
        k = np.arange(pb.N - 1)
        s_e = pb.s[k] + f * np.diff(pb.s)
        m = motion_at(
            build_points(pb, s_e), k, np.full(k.size, f), pb.s, res.sddot, res.sdot**2, F_lo, F_hi
        )
        got = m.internal.transpose(1, 0, 2).reshape(-1, 3 * n)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-4 * np.abs(want).max())


# ------------------------------------------------------------------ targets of the issue


@pytest.mark.parametrize("strategy", ["none", "optimal", "fuzzy"])
@pytest.mark.parametrize("name", ["paper", "stretch"])
def test_refined_plans_hold_every_limit_between_grid_points(name, strategy, stretch):
    """Target: max_ratio ≤ 1 + 1e-3 after refinement, confirmed by a check 10× denser."""
    sc = load_scenario("paper") if name == "paper" else stretch
    res = plan(sc, strategy)
    chk = res.continuous_check
    assert res.status == "ok", res.message
    assert chk is not None and chk.passed and chk.max_ratio <= 1 + TOL
    dense, where, row = dense_check(res, 10 * sc.planner.check_samples)
    assert dense <= 1 + TOL, (dense, where, row)
    # the default sampling did not miss anything the dense check finds
    assert dense <= chk.max_ratio + TOL / 4


def test_uniform_grid_plans_exceed_the_limits_between_nodes_and_say_so(stretch):
    """Without refinement the stretch path exceeds a limit between grid points."""
    res = plan(stretch, "optimal", refine=False)
    chk = res.continuous_check
    assert res.status == "limits_exceeded"
    assert chk.max_ratio > 1 + TOL and not chk.passed and chk.refinements == 0
    assert f"{chk.max_ratio:.6g}" in res.message and chk.joint in res.message
    # the uniform-grid plan is today's plan: same grid, the reference time
    assert res.s.shape[0] == stretch.grid_points
    assert res.traversal_time == pytest.approx(
        plan(stretch, "optimal", check=False).traversal_time, rel=1e-12
    )


def test_paper_reference_numbers_are_reproduced_without_refinement():
    sc = load_scenario("paper")
    none = plan(sc, "none", refine=False)
    opt = plan(sc, "optimal", refine=False)
    # design.md §6: an independent convex solve (Verscheure et al. 2009) gives 0.7330 s
    # and 0.4776 s; colift's uniform-grid optimum is 0.4773 s (README)
    assert none.traversal_time == pytest.approx(0.7330, rel=5e-4)
    assert opt.traversal_time == pytest.approx(0.4776, rel=5e-3)
    assert none.s.shape[0] == opt.s.shape[0] == 1001


def test_default_check_would_miss_the_stretch_peak_without_inside_samples(stretch):
    """The samples inside each interval are what finds the peak near full stretch."""
    sc = stretch.with_planner(check_samples=0, refine=False, accept_unchecked=True)
    res = plan(sc, "none")
    assert res.continuous_check.max_ratio < 1 + TOL  # nodes and ends alone look fine
    assert dense_check(res, 20)[0] > 1 + TOL  # but the arm exceeds between them
    assert plan(stretch.with_planner(refine=False), "none").continuous_check.max_ratio > 1 + TOL


@pytest.mark.parametrize("method", ["tighten", "insert"])
def test_both_refinement_methods_converge_on_paper_optimal(method):
    # collocation: the uniform-grid optimum exceeds rows at the interval ends
    sc = load_scenario("paper").with_planner(refine_method=method, discretization="collocation")
    res = plan(sc, "optimal")
    chk = res.continuous_check
    assert res.status == "ok" and chk.passed and chk.refinements >= 1
    if method == "insert":
        assert chk.grid_final > chk.grid_initial == 1001
        assert res.s.shape[0] == chk.grid_final and np.all(np.diff(res.s) > 0)
        assert np.ptp(np.diff(res.s)) > 0  # a non-uniform grid
    else:
        assert chk.grid_final == 1001
    # refining costs at most a little time against the uniform-grid plan
    T0 = plan(sc, "optimal", refine=False).traversal_time
    assert T0 <= res.traversal_time <= 1.002 * T0


def test_refinement_cap_gives_limits_exceeded_and_exit_1(tmp_path, capsys, stretch):
    sc = stretch.with_planner(max_refinements=0)
    res = plan(sc, "optimal")
    assert res.status == "limits_exceeded" and "refinement cap" in res.message
    path = tmp_path / "s.toml"
    path.write_text(scenario_to_toml(sc))
    out = tmp_path / "r.json"
    assert main(["plan", str(path), "--strategy", "optimal", "-o", str(out)]) == 1
    text = capsys.readouterr().out
    assert "limits_exceeded" in text and "between grid points" in text
    doc = json.loads(out.read_text())
    cc = doc["continuous_check"]
    assert doc["status"] == "limits_exceeded"
    assert set(cc) >= {"samples", "max_ratio", "where_s", "joint", "refinements", "grid_final"}
    assert cc["max_ratio"] == pytest.approx(res.continuous_check.max_ratio)
    assert len(doc["internal_wrenches_end"]["left"]) == doc["grid"] - 1


def test_json_and_summary_carry_the_check(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["plan", "paper", "--strategy", "optimal", "--grid", "301", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    doc = json.loads(out.read_text())
    cc = doc["continuous_check"]
    assert f"{cc['max_ratio']:.5f}" in text and cc["joint"] in text
    assert cc["max_ratio"] <= 1 + TOL and cc["grid_final"] == doc["grid"] == len(doc["s"])
    assert doc["schema_version"] == 3  # issue 10: N robots, qd and qdd


def test_no_refine_flag_keeps_the_uniform_grid(tmp_path, capsys):
    out = tmp_path / "r.json"
    code = main(["plan", "paper", "--strategy", "optimal", "--no-refine", "-o", str(out)])
    doc = json.loads(out.read_text())
    assert doc["continuous_check"]["refinements"] == 0
    assert doc["continuous_check"]["method"] == "none"
    assert doc["continuous_check"]["grid_final"] == 1001
    assert doc["traversal_time"] == pytest.approx(0.4776, rel=5e-3)  # design.md §6
    # a plan whose check fails is reported as such, exit 1
    assert (code == 1) == (doc["status"] == "limits_exceeded")


def test_topp_on_a_non_uniform_grid_matches_toppra():
    sc = load_scenario("paper")
    rng = np.random.default_rng(3)
    s = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0, 1, 400)]))
    pb = build_problem(sc, s)
    res = plan(sc, "none", problem=pb, check=False)
    T = toppra_time(fix_eta(torque_box(pb), None), s)
    assert res.traversal_time == pytest.approx(T, rel=1e-3)
    assert res.traversal_time == pytest.approx(0.7330, rel=5e-3)


@pytest.mark.parametrize("name", ["paper", "curve", "stretch"])
def test_interpolation_scheme_matches_toppra(name, stretch):
    """``[planner] discretization = "interpolation"`` against toppra's own interpolation
    scheme (``canlinear_colloc_to_interpolate``) on the same rows, uniform and not. On
    ``stretch`` the rows of the next point have x-only rows (zero inertia after the
    shift) that only the stage MVC enforces: dropping them gains 0.8 % there."""
    sc = (stretch if name == "stretch" else load_scenario(name)).with_planner(
        discretization="interpolation"
    )
    rng = np.random.default_rng(5)
    for s in (np.linspace(0, 1, 201), np.sort(np.r_[0.0, 1.0, rng.uniform(0, 1, 199)])):
        pb = build_problem(sc, s)
        res = plan(sc, "none", problem=pb, check=False)
        assert res.extras["discretization"] == "interpolation"
        T = toppra_time(fix_eta(torque_box(pb), None), s, interpolation=True)
        assert res.traversal_time == pytest.approx(T, rel=1e-6)
    # and it is not collocation's time (the comparison can tell them apart)
    T_col = toppra_time(fix_eta(torque_box(pb), None), s)
    assert abs(res.traversal_time - T_col) > 1e-5 * T_col


def test_optimal_interpolation_needs_no_refinement_on_paper():
    """By default ``optimal`` (by elimination) holds its rows at both ends of every
    interval: the end-of-interval η always exists, and the check passes first time."""
    res = plan(load_scenario("paper"), "optimal")
    chk = res.continuous_check
    assert res.extras["discretization"] == "interpolation"
    assert chk.passed and chk.refinements == 0
    assert res.extras["eta_end_lp_fallbacks"] == 0
    assert res.extras["eta_end_max_relative_violation"] < 1e-9
    assert res.traversal_time == pytest.approx(0.4776, rel=5e-3)  # design.md §6


def test_interpolation_with_stage_lps_is_refused():
    from colift.errors import StrategyError

    sc = load_scenario("paper").with_grid(51)
    sc = sc.with_planner(optimal_method="lp", discretization="interpolation")
    with pytest.raises(StrategyError, match="planner.discretization"):
        plan(sc, "optimal", check=False)
    # auto falls back to collocation with the stage LPs
    res = plan(sc.with_planner(discretization="auto"), "optimal", check=False)
    assert res.extras["discretization"] == "collocation"


def test_refine_grid_cuts_only_the_named_intervals():
    s = np.linspace(0, 1, 6)
    new = refine_grid(s, np.array([1, 3]), np.array([2, 4]))
    want = np.sort(np.concatenate([s, [0.3], [0.65, 0.7, 0.75]]))
    np.testing.assert_allclose(new, want)


@pytest.mark.parametrize(
    "field, value",
    [
        ("check_samples", -1),
        ("check_samples", 1000),
        ("tolerance", -0.1),
        ("tolerance", 0.9),
        ("refine", "yes"),
        ("max_refinements", 99),
        ("refine_method", "magic"),
        ("discretization", "trapezoid"),
        ("mvc_cap", 1e9),
        ("start_speed", 1e155),
        ("end_speed", 2e4),
    ],
)
def test_bad_planner_settings_name_the_field(tmp_path, capsys, field, value):
    d = variant()
    d["planner"] = {field: value}
    path = tmp_path / "bad.toml"
    text = Path(path)
    lines = scenario_to_toml(load_scenario("paper")).splitlines()
    i = lines.index("[planner]")
    val = f'"{value}"' if isinstance(value, str) else str(value)
    lines = [ln for ln in lines if not ln.startswith(f"{field} =")]
    lines.insert(i + 1, f"{field} = {val}")
    text.write_text("\n".join(lines) + "\n")
    assert main(["plan", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"planner.{field}" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(("strategy", "points"), [("optimal", 121), ("none", 161)])
def test_a_peak_next_to_an_interval_end_is_found(stretch, strategy, points):
    """On `stretch` at coarse grids a torque passes zero inside an interval and peaks
    (1.08 and 1.07 of its limit) between the last inner sample and the interval's end:
    the old check (a parabola only around the largest sample) passed these plans as ok.
    A plan reported ok must hold under a check ten times denser."""
    res = plan(stretch.with_grid(points), strategy)
    assert res.status == "ok"
    dense, _, _ = dense_check(res, 20)
    assert dense <= 1.0 + res.scenario.planner.tolerance
    assert res.continuous_check.refinements >= 1  # it was found, then refined away


def test_interpolation_too_large_to_eliminate_says_both_ways_out():
    """Two UR5s, eliminate + interpolation: the elimination is too large, and the stage
    LPs refuse interpolation; the one line must say so (it only said "use lp")."""
    from colift.errors import StrategyError

    sc = load_scenario("ur5-pair").with_grid(21)
    sc = sc.with_planner(optimal_method="eliminate", discretization="interpolation")
    with pytest.raises(StrategyError, match="discretization = 'collocation'"):
        plan(sc, "optimal", check=False)


def _zoom_reference(values, tol):
    """Which intervals the check zooms into, by its rule applied to every row (no
    candidate filter): a concave parabola through three consecutive samples peaking
    between the outer two above ``1 + tol/2`` and above the row's top by ``PEAK_GAIN``,
    or a step between samples over ``ZOOM_STEP`` with ``top + step > 1 + tol/2``."""
    from colift.planning.continuous import PEAK_GAIN, ZOOM_STEP

    a, b, c = values[:, :-2], values[:, 1:-1], values[:, 2:]
    hit = np.zeros(values.shape[0], dtype=bool)
    for k in range(values.shape[0]):
        for r in range(values.shape[2]):
            top = values[k, :, r].max()
            for j in range(a.shape[1]):
                curv = a[k, j, r] - 2 * b[k, j, r] + c[k, j, r]
                if curv < 0:
                    off = (a[k, j, r] - c[k, j, r]) / (2 * curv)
                    peak = b[k, j, r] - (c[k, j, r] - a[k, j, r]) ** 2 / (8 * curv)
                    if abs(off) <= 1 and peak > 1 + tol / 2 and peak > top + PEAK_GAIN:
                        hit[k] = True
            step = np.abs(np.diff(values[k, :, r])).max()
            if step > ZOOM_STEP and top + step > 1 + tol / 2:
                hit[k] = True
    return hit


@pytest.mark.parametrize("backend", ["python"] + (["c"] if native.PASSES else []))
@pytest.mark.parametrize("tol", [0.0, 1e-3])
def test_zoom_tests_only_rows_that_can_reach_the_limit(tol, backend):
    """_zoom_intervals skips rows whose samples stay below (1 + tol/2)/2; it must flag the
    same intervals as the rule applied to every row, on random samples, on parabolas
    peaking near the limit, and on the tightest steep case (a step from 0 to just over
    half the limit), which a higher cut-off would miss (in numpy and compiled; the
    largest sample per interval and row the same to the bit)."""
    from colift.planning.continuous import _zoom_intervals, _zoom_of_parts

    rng = np.random.default_rng(9)
    x = np.linspace(-1, 1, 4)[None, :, None]
    cases = [
        rng.uniform(0, 1.2, (60, 4, 5)),
        np.maximum(
            rng.uniform(0.5, 1.2, (60, 1, 5))
            - rng.uniform(0, 2, (60, 1, 5)) * (x - rng.uniform(-1.5, 1.5, (60, 1, 5))) ** 2,
            0,
        ),
    ]
    edge = np.zeros((2, 4, 1))
    edge[0, 3, 0] = edge[1, 3, 0] = 0.5 * (1 + tol / 2) + 1e-9
    edge[1, 3, 0] -= 2e-9  # just under: no row can be flagged
    cases.append(edge)
    for v in cases:
        np.testing.assert_array_equal(_zoom_intervals(v, tol, backend), _zoom_reference(v, tol))
        parts = (np.ascontiguousarray(v[:, 0]), np.ascontiguousarray(v[:, 1:-1]), v[:, -1])
        top = _zoom_of_parts(*parts, tol, backend)[1]
        assert np.array_equal(top, v.max(axis=1))
    assert _zoom_intervals(edge, tol, backend).tolist() == [True, False]


def test_a_plan_checked_at_the_ends_only_is_never_ok(stretch):
    """Issue 24 §1: `check_samples = 0` passed `stretch` as ok while its export at 100 kHz
    reached 1.0647 of a limit. It is refused unless the user accepts an unchecked plan,
    whose status then says so; export and replay refuse it."""
    from colift import ScenarioError
    from colift.output.export import PlanNotFeasibleError, sample_plan

    with pytest.raises(ScenarioError, match=r"^planner.check_samples: 0 checks only"):
        stretch.with_planner(check_samples=0)
    sc = stretch.with_planner(check_samples=0, refine=False, accept_unchecked=True)
    res = plan(sc, "none")
    assert res.status == "unchecked" and not res.ok
    with pytest.raises(PlanNotFeasibleError):
        sample_plan(res, 1000)


def test_interval_points_are_evenly_inside_each_interval():
    """By hand: 3 points inside [0, 1] and [1, 3] at quarters of each."""
    s_q, k_q, f_q = interval_points(np.array([0.0, 1.0, 3.0]), 3)
    np.testing.assert_allclose(s_q, [0.25, 0.5, 0.75, 1.5, 2.0, 2.5], rtol=0, atol=1e-15)
    assert k_q.tolist() == [0, 0, 0, 1, 1, 1]
    np.testing.assert_allclose(f_q, [0.25, 0.5, 0.75] * 2, rtol=0, atol=1e-15)


def _parabola_samples(vertex: float, peak: float, curv: float = 0.05, n: int = 5) -> np.ndarray:
    """Samples ``j = 0 … n − 1`` (one spacing apart) of ``peak − curv (j − vertex)²``."""
    j = np.arange(n, dtype=float)
    return peak - curv * (j - vertex) ** 2


@pytest.mark.parametrize(
    "vertex, peak, suspect, why",
    [
        (0.3, 1.01, True, "vertex 0.7 spacings left of the only triple's middle"),
        (2.5, 1.01, True, "vertex midway between two samples"),
        (2.5, 0.99, False, "a peak between samples but below the limit"),
        (2.0, 1.01, False, "the peak is a sample: nothing hides between samples"),
        (1.5, 1.0004, False, "1e-4 under 1 + tol/2: an estimate of twice the rise would pass it"),
    ],
)
def test_peak_suspects_of_parabolas_sampled_by_hand(vertex, peak, suspect, why):
    """The three-point parabola of the check recovers an exact parabola's vertex
    (tolerance 1e-3, so the line is at 1.0005); the rows are flagged exactly where the
    hidden peak passes it. One row per case, samples built by hand."""
    from colift.planning.continuous import _peak_suspects, _zoom_intervals

    v = _parabola_samples(vertex, peak)[None, :]
    assert bool(_peak_suspects(v, v.max(axis=1), 1e-3)[0]) is suspect, why
    # and the zoom's rule, which adds the steep rows (none on a flatter parabola: its
    # steps stay under ZOOM_STEP), in numpy and compiled
    flat = _parabola_samples(vertex, peak, curv=0.005)[None, :, None]
    assert np.abs(np.diff(flat, axis=1)).max() < 0.1
    for backend in ["python"] + (["c"] if native.PASSES else []):
        assert bool(_zoom_intervals(flat, 1e-3, backend)[0]) is suspect, (why, backend)
