"""Smooth plans (issue 20): joint jerk and torque-rate limits, ``s̈ = 0`` at both ends.

Schema and bad input here; the jerk along the path, the check and the planner below.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from conftest import variant
from oracles import smooth_time_ipopt
from scipy.integrate import quad
from scipy.optimize import brentq

from colift import ColiftError, load_scenario, plan, scenario_from_dict
from colift.cli import main
from colift.output.export import sample_plan
from colift.planning.continuous_smooth import EDGE, check_smooth, smooth_motion
from colift.problem.points import build_points
from colift.problem.problem import build_problem
from colift.problem.smooth_rows import jerk_family, torque_rate_family
from colift.results.consistency import check_plan_consistency
from colift.results.document import result_to_dict, validate_result
from colift.scenario import scenario_to_toml
from colift.topp.smooth import smooth_at

JERK = (400.0, 400.0, 400.0)
RATE = (4000.0, 4000.0, 4000.0)


def with_smooth(sc, jerk=JERK, rate=RATE, **planner):
    rob = tuple(
        dataclasses.replace(r, jerk_limits=jerk, torque_rate_limits=rate) for r in sc.robots
    )
    sc = dataclasses.replace(sc, robots=rob)
    return sc.with_planner(**planner) if planner else sc


@pytest.mark.parametrize(
    "field, value, needle",
    [
        ("jerk_limits", [3.0, -1.0, 3.0], "robots[0].jerk_limits[1]"),
        ("jerk_limits", [3.0, 3.0], "robots[0].jerk_limits"),
        ("torque_rate_limits", [3.0, float("nan"), 3.0], "robots[0].torque_rate_limits[1]"),
        ("torque_rate_limits", "fast", "robots[0].torque_rate_limits"),
    ],
)
def test_bad_smooth_limits_name_robot_and_field(tmp_path, capsys, field, value, needle):
    d = variant()
    d["robots"][0][field] = value
    with pytest.raises(ColiftError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        scenario_from_dict(d)
    text = scenario_to_toml(scenario_from_dict(variant()))
    if isinstance(value, list):
        val = "[" + ", ".join("nan" if v != v else repr(float(v)) for v in value) + "]"
    else:
        val = f'"{value}"'
    text = text.replace("[[robots]]\n", f"[[robots]]\n{field} = {val}\n", 1)
    p = tmp_path / "bad.toml"
    p.write_text(text)
    out = tmp_path / "o.json"
    assert main(["plan", str(p), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and not out.exists()


def test_bad_smooth_ends_names_the_field():
    d = variant()
    d.setdefault("planner", {})["smooth_ends"] = "yes"
    with pytest.raises(ColiftError, match=r"planner\.smooth_ends.*'yes'"):
        scenario_from_dict(d)


def test_smooth_fields_round_trip_through_toml(tmp_path):
    sc = with_smooth(load_scenario("paper"), jerk=(math.inf, 50.0, 60.0), smooth_ends=True)
    text = scenario_to_toml(sc)
    assert "jerk_limits = [inf, 50.0, 60.0]" in text and "smooth_ends = true" in text
    p = tmp_path / "r.toml"
    p.write_text(text)
    back = load_scenario(str(p))
    assert back.robots == sc.robots and back.planner.smooth_ends


def test_spatial_smooth_fields_round_trip(tmp_path):
    sc = load_scenario("ur5-pair")
    rob = tuple(dataclasses.replace(r, jerk_limits=(500.0,) * 6) for r in sc.robots)
    sc = dataclasses.replace(sc, robots=rob)
    assert sc.robots[0].jerk_limits == (500.0,) * 6
    p = tmp_path / "r.toml"
    p.write_text(scenario_to_toml(sc))
    back = load_scenario(str(p))
    assert back.robots[0].jerk_limits == (500.0,) * 6 and back.robots[1].torque_rate_limits is None
    with pytest.raises(ColiftError, match=r"robots\['left'\]\.jerk_limits"):
        dataclasses.replace(sc.robots[0], jerk_limits=(1.0, -2.0, 1.0, 1.0, 1.0, 1.0))


# ---------------------------------------------------------------- the plan and its check

N_PAPER = 121
#: about 70 % of the smooth plan's peak torque rate with the jerk limit alone (measured:
#: 3643 N·m/s on right.joint2), so that both families bind
PAPER_RATE = (2500.0,) * 3


@pytest.fixture(scope="module")
def paper_smooth():
    """The smooth ``none`` plan of `paper` (jerk and torque-rate limits, smooth ends)."""
    sc = with_smooth(
        load_scenario("paper").with_grid(N_PAPER),
        jerk=(200.0,) * 3,
        rate=PAPER_RATE,
        smooth_ends=True,
    )
    res = plan(sc, "none")
    return sc, res, build_problem(sc, res.s)


def test_smooth_plan_is_ok_and_within_every_limit(paper_smooth):
    sc, res, pb = paper_smooth
    assert res.status == "ok", res.message
    chk = res.continuous_check
    assert chk.passed and chk.max_ratio <= 1 + sc.planner.tolerance
    # the check covered both families (their labels are among its rows)
    _, every = check_smooth(pb, res.sdot**2, res.sddot_nodes, res.eta, 2, False)
    assert any(lab.endswith(".jerk") for lab in every.labels)
    assert any(lab.endswith(".torque_rate") for lab in every.labels)
    assert np.abs(res.qddd).max() <= 200.0 * (1 + sc.planner.tolerance)
    assert np.abs(res.tau_dot).max() <= 2500.0 * (1 + sc.planner.tolerance)
    # and it is slower than the time-optimal plan, which it must not claim to be
    assert res.traversal_time > plan(load_scenario("paper").with_grid(N_PAPER)).traversal_time


def test_smooth_ends_start_and_stop_at_the_holding_torques(paper_smooth):
    sc, res, pb = paper_smooth
    assert res.sddot_nodes[0] == 0.0 and res.sddot_nodes[-1] == 0.0
    assert res.sddot_end == 0.0
    assert np.all(res.qdd[:, [0, -1]] == 0.0)
    # at rest with s̈ = 0 the torque is the gravity row of eq. (21) alone
    tau = pb.index.join(list(res.torques))
    np.testing.assert_allclose(tau[[0, -1]], pb.c[[0, -1]], rtol=0, atol=1e-9)
    # without smooth_ends the same limits start with s̈ > 0 (the flag does something)
    free = plan(sc.with_planner(smooth_ends=False), "none", check=False)
    assert free.sddot_nodes[0] > 1.0 and free.sddot_nodes[-1] < -1.0


def _time_of(pb, x, u, k):
    """``t(s) − t(s_k)`` inside interval ``k`` by adaptive quadrature of ``1/ṡ``."""
    s0, s1 = pb.s[k], pb.s[k + 1]

    def sd(r):
        f = np.array([(r - s0) / (s1 - s0)])
        return float(np.sqrt(smooth_at(pb.s, x, u, np.array([k]), f)[0][0]))

    return lambda r: quad(lambda v: 1.0 / sd(v), s0, r, epsabs=1e-15, epsrel=1e-13)[0]


def test_jerk_is_the_second_time_difference_of_the_planned_joint_velocity(paper_smooth):
    """``q⃛`` of the check against a five-point difference in time of ``q̇ = q′ṡ`` on the
    plan's own motion: ``s(t)`` by quadrature of ``1/ṡ`` and root finding, ``q′`` from
    the kind at those ``s``; no ``q‴`` and no ``3 q″ ṡ s̈`` term involved."""
    sc, res, pb = paper_smooth
    x, u = res.sdot**2, res.sddot_nodes
    F_int = np.einsum("nij,nj->ni", pb.grasp.B, res.eta)
    for k in (8, N_PAPER // 2, N_PAPER - 12):
        t_of = _time_of(pb, x, u, k)
        s0, s1 = pb.s[k], pb.s[k + 1]
        sc_ = 0.5 * (s0 + s1)
        tc = t_of(sc_)
        tau = 0.04 * t_of(s1)
        ss = [
            brentq(lambda r, t=tc + j * tau, f=t_of: f(r) - t, s0, s1, xtol=1e-16)
            for j in range(-2, 3)
        ]
        pts = build_points(pb, np.array(ss))
        kk = np.full(5, k)
        xs = smooth_at(pb.s, x, u, kk, (np.array(ss) - s0) / (s1 - s0))[0]
        qd = np.concatenate([jp.dq for jp in pts.joints], axis=1) * np.sqrt(xs)[:, None]
        fd = (-qd[4] + 16 * qd[3] - 30 * qd[2] + 16 * qd[1] - qd[0]) / (12 * tau**2)
        sm = smooth_motion(pb, x, u, F_int, np.array([k]), np.array([0.5]))
        err = np.abs(sm.qddd[0] - fd).max()
        assert err <= 1e-4 * 200.0, (k, sm.qddd[0], fd)
        # the 3 q″ ṡ s̈ term is far above that error there (dropping it would fail)
        ddq = np.concatenate([jp.ddq for jp in pts.joints], axis=1)[2]
        uc = smooth_at(pb.s, x, u, np.array([k]), np.array([0.5]))[1][0]
        assert np.abs(3 * ddq * np.sqrt(xs[2]) * uc).max() > 100 * 1e-4 * 200.0


def test_planner_rows_are_the_motions_jerk_and_torque_rate(paper_smooth):
    """The LP's rows (RateFamily at the nodes, with the interval's u′) against the
    check's values just after each node (``f = EDGE``), which differentiate the motion
    itself; a sign flipped in a row's coefficients misses by far more."""
    sc, res, pb = paper_smooth
    x, u = res.sdot**2, res.sddot_nodes
    N = pb.N
    p = np.arange(1, N - 2)
    g = (u[p + 1] - u[p]) / np.diff(pb.s)[p]
    F_int = np.einsum("nij,nj->ni", pb.grasp.B, res.eta)
    sm = smooth_motion(pb, x, u, F_int, p, np.full(p.size, EDGE))
    sd = np.sqrt(x[p])[:, None]
    jf = jerk_family(pb)
    rf = torque_rate_family(pb, np.zeros((N, pb.d.shape[-1])))
    for fam, got, lim in ((jf, sm.qddd, 200.0), (rf, sm.tau_dot, 2500.0)):
        row = sd * (
            fam.a[p] * g[:, None] + fam.b[p] * u[p, None] + fam.c[p] * x[p, None] + fam.d[p]
        )
        assert np.abs(row - got).max() <= 0.02 * lim
        flipped = sd * (fam.a[p] * g[:, None] - fam.b[p] * u[p, None] + fam.c[p] * x[p, None])
        assert np.abs(flipped + sd * fam.d[p] - got).max() > 0.2 * lim


def test_check_finds_jerk_and_torque_rate_beyond_lower_limits(paper_smooth):
    sc, res, pb = paper_smooth
    half = with_smooth(sc, jerk=(100.0,) * 3, rate=(1250.0,) * 3)
    pbh = build_problem(half, res.s)
    worst, every = check_smooth(pbh, res.sdot**2, res.sddot_nodes, res.eta, 2, False)
    i, j = divmod(int(np.argmax(every.ratio)), every.ratio.shape[1])
    assert worst.max() == pytest.approx(2.0, rel=2e-3)
    assert every.labels[j].endswith((".jerk", ".torque_rate"))


def test_fuzzy_refuses_smooth_limits_in_one_line(tmp_path, capsys):
    sc = with_smooth(load_scenario("paper").with_grid(41))
    with pytest.raises(ColiftError, match="strategy.*fuzzy.*smooth"):
        plan(sc, "fuzzy")
    p = tmp_path / "s.toml"
    p.write_text(scenario_to_toml(sc))
    out = tmp_path / "o.json"
    assert main(["plan", str(p), "--strategy", "fuzzy", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fuzzy" in err[0] and not out.exists()


def test_optimal_smooth_plan_is_faster_than_none_and_checked(paper_smooth):
    sc, res, pb = paper_smooth
    opt = plan(sc, "optimal")
    assert opt.status == "ok", opt.message
    assert opt.traversal_time < res.traversal_time
    # its internal wrench moves (η is a variable), and the torque rate stays bounded
    assert np.abs(np.diff(opt.eta, axis=0)).max() > 0
    assert np.abs(opt.tau_dot).max() <= 2500.0 * (1 + sc.planner.tolerance)



def record_smooth_solves(monkeypatch) -> list:
    """Every sequential LP a plan solves, as ``(lp, solution)``, in order."""
    import colift.planning.smooth as smooth_mod

    real, seen = smooth_mod.solve_smooth, []

    def recording(lp, *args):
        sol = real(lp, *args)
        seen.append((lp, sol))
        return sol

    monkeypatch.setattr(smooth_mod, "solve_smooth", recording)
    return seen


def test_sequential_lp_stops_only_where_no_step_gains(paper_smooth, monkeypatch):
    """The iterations stop at a point from which the sequential LP, started again there
    with a trust region of its own, gains less than twice ``T_RTOL``. Measured: an
    iteration cap of 2 ends at T = 0.947 s on this plan, from which the re-start gains
    0.85 %; a wrong sign of the predicted gain fails it too (the LPs by the banded
    interior point method; with HiGHS: 0.966 s and 0.7 %)."""
    from colift.topp.smooth_lp import T_RTOL, solve_smooth

    sc, _, _ = paper_smooth
    seen = record_smooth_solves(monkeypatch)
    res = plan(sc, "none", check=False)
    lp, sol = seen[0]
    assert sol.status == "ok"
    again = solve_smooth(lp, None, sol.x)
    assert again.status == "ok"
    assert again.T >= sol.T * (1.0 - 2.0 * T_RTOL)
    assert res.traversal_time == pytest.approx(sol.T, rel=1e-12)


def test_an_interval_whose_sdot_squared_dips_below_zero_never_ends():
    """One interval, ``s̈`` linear from −1.4 to 0.6 (``Δ = 1``): ``ṡ²(σ) = x₀ − 2.8σ + 2σ²``
    has its minimum ``x₀ − 0.98`` at ``σ = 0.7`` (by hand). 1e-10 below zero the motion
    stops inside (T = inf) although every quadrature node misses the 1.4e-5 wide dip;
    0.2 above it, T is ``∫ dσ/√ṡ²`` (scipy's quad; measured: 1e-2 above, the 16-point
    quadrature is 0.65 % off, the one place where the interval times are not accurate)."""
    from colift.topp.smooth import smooth_times

    s, u = np.array([0.0, 1.0]), np.array([-1.4, 0.6])
    for x_min, finite in ((-1e-10, False), (0.2, True)):
        x0 = 0.98 + x_min
        x = np.array([x0, x0 - 0.8])  # x₁ = x₀ + (u₀ + u₁) Δ
        T = smooth_times(s, x, u)[-1]
        if not finite:
            assert T == np.inf
            continue
        ref = quad(lambda v, a=x0: 1.0 / math.sqrt(a - 2.8 * v + 2 * v * v), 0, 1, points=[0.7])[0]
        assert T == pytest.approx(ref, rel=1e-3)


def test_third_derivative_at_the_ends_of_the_path(paper_smooth):
    """``q‴`` at s = 0 and 1 (one-sided stencils) and inside, against a quartic fitted
    by least squares to the kind's exact ``q″`` at nine points 2e-3 apart (numpy's
    polyfit: an independent difference rule)."""
    from colift.problem.smooth_rows import third_derivative

    _, _, pb = paper_smooth
    at = np.array([0.0, 0.37, 1.0])
    got = third_derivative(pb, at)
    for i, s0 in enumerate(at):
        side = 1.0 if s0 == 0.0 else (-1.0 if s0 == 1.0 else 0.0)
        off = 2e-3 * (np.arange(9) - (0 if side else 4)) * (side or 1.0)
        pts = build_points(pb, s0 + off)
        ddq = np.concatenate([jp.ddq for jp in pts.joints], axis=1)
        fits = [np.polyfit(off, ddq[:, j], 4) for j in range(ddq.shape[1])]
        ref = np.array([np.polyval(np.polyder(c), 0.0) for c in fits])
        np.testing.assert_allclose(got[i], ref, rtol=0, atol=1e-4 * np.abs(ref).max())


# ------------------------------------------------- the gap to an independent NLP (IPOPT)


def _ipopt_gap(sc, jerk, rate, K):
    """``(T_colift − T_ipopt)/T_ipopt`` of the smooth ``none`` plan of ``sc`` against the
    direct collocation in time of :func:`oracles.smooth_time_ipopt` (the same torque rows
    with ``η = 0``, the same jerk and torque-rate limits, ``s̈ = 0`` at both ends)."""
    res = plan(sc, "none")
    assert res.status == "ok", res.message
    pb = build_problem(sc, res.s)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    nq = dq.shape[1]
    R = None if rate is None else np.full(nq, rate)
    guess = (res.t, res.s, res.sdot, res.sddot_nodes)
    T = smooth_time_ipopt(
        pb.s, pb.a, pb.b, pb.c, pb.limits, dq, ddq, np.full(nq, jerk), R, guess, K
    )
    return (res.traversal_time - T) / T


def test_gap_to_ipopt_planar():
    """Measured: +2.0 % on `paper` at 201 points against IPOPT's 41 time nodes (+1.3 % at
    301 and 61; the gap shrinks with the grid: the first and last intervals are a
    constant path jerk, a restriction of the true jerk-limited start)."""
    sc = with_smooth(
        load_scenario("paper").with_grid(201), (200.0,) * 3, (2500.0,) * 3, smooth_ends=True
    )
    gap = _ipopt_gap(sc, 200.0, 2500.0, 40)
    assert -0.005 < gap < 0.03, gap


def test_gap_to_ipopt_spatial():
    """Measured: +1.5 % on `ur5-pair` at 61 points (jerk limits only) against IPOPT's 41
    time nodes (docs/results.md)."""
    sc = load_scenario("ur5-pair").with_grid(61).with_planner(smooth_ends=True)
    rob = tuple(dataclasses.replace(r, jerk_limits=(200.0,) * 6) for r in sc.robots)
    gap = _ipopt_gap(dataclasses.replace(sc, robots=rob), 200.0, None, 40)
    assert -0.005 < gap < 0.03, gap


# ------------------------------------------------------------------------ the result file


def test_result_json_carries_the_smooth_motion_and_is_consistent(paper_smooth, tmp_path):
    sc, res, pb = paper_smooth
    doc = json.loads(json.dumps(result_to_dict(res)))
    validate_result(doc)
    check_plan_consistency(doc)  # t by quadrature, torques with the nodes' own s̈
    assert doc["sddot_nodes"][0] == 0.0 and len(doc["sddot_nodes"]) == pb.N
    assert np.asarray(doc["qddd"]["left"]).shape == (pb.N, 3)
    np.testing.assert_array_equal(np.asarray(doc["tau_dot"]["right"]), res.tau_dot[1])
    assert doc["jerk_limits"]["left"] == [200.0] * 3
    # an edited s̈ at a node no longer matches the file's torques
    bad = json.loads(json.dumps(doc))
    bad["sddot_nodes"][40] *= 1.5
    with pytest.raises(ColiftError, match=r"result\.(t|torques):"):
        check_plan_consistency(bad)
    # a time-optimal plan has none of it
    plain = result_to_dict(plan(load_scenario("paper").with_grid(41), "none"))
    assert plain["sddot_nodes"] is None and plain["qddd"] is None
    # export samples the smooth motion itself, with its jerk and torque rate
    p = tmp_path / "r.json"
    p.write_text(json.dumps(doc))
    out = tmp_path / "e.csv"
    assert main(["export", str(p), "--out", str(out), "--rate", "1000"]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert "left.joint1.qddd" in header and "right.joint3.tau_dot" in header


def test_exported_smooth_optimal_motion_ends_at_the_plans_last_internal_wrench(paper_smooth):
    """A smooth ``optimal`` plan moves its internal wrench along the path (η is a
    variable); sampled at its end time, the export gives the plan's own last node's
    wrench (not the last interval's first) and joint torques."""
    sc, _, _ = paper_smooth
    res = plan(sc, "optimal")
    assert res.status == "ok", res.message
    assert np.abs(res.internal[:, -1] - res.internal[:, -2]).max() > 1e-6
    tr = sample_plan(res, 1000.0)
    np.testing.assert_allclose(tr.internal[:, -1], res.internal[:, -1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr.tau[:, -1], res.torques[:, -1], rtol=0, atol=1e-6)


def test_exported_smooth_motion_keeps_its_limits_in_time(paper_smooth):
    """At 1 kHz, the sampled motion's own differences in time: ``Δq̈/Δt`` within the
    jerk limit, ``Δτ/Δt`` within the torque-rate limit, ``s̈ = 0`` at both ends; the
    time-optimal plan's torque changes by a large part of its limit in one period."""
    sc, res, pb = paper_smooth
    tr = sample_plan(res, 1000.0)
    assert tr.sddot[0] == 0.0 and abs(tr.sddot[-1]) < 1e-9
    assert tr.t[-1] == res.traversal_time and tr.s[-1] == 1.0
    dt = np.diff(tr.t)[:, None]
    qdd = np.concatenate(list(tr.qdd), axis=1)
    tau = np.concatenate(list(tr.tau), axis=1)
    tol = 1 + sc.planner.tolerance
    assert (np.abs(np.diff(qdd, axis=0)) / dt).max() <= 200.0 * tol
    assert (np.abs(np.diff(tau, axis=0)) / dt).max() <= 2500.0 * tol
    assert np.abs(tr.qddd).max() <= 200.0 * tol
    bang = sample_plan(plan(load_scenario("paper").with_grid(N_PAPER)), 1000.0)
    tau_b = np.concatenate(list(bang.tau), axis=1)
    assert (np.abs(np.diff(tau_b, axis=0)) / np.diff(bang.t)[:, None]).max() > 10 * 2500.0


def test_compare_smooth_sets_the_plans_side_by_side(capsys, tmp_path):
    sc = with_smooth(load_scenario("paper").with_grid(61), (200.0,) * 3, PAPER_RATE)
    p = tmp_path / "s.toml"
    p.write_text(scenario_to_toml(sc))
    out = tmp_path / "c.json"
    assert main(["compare", str(p), "--smooth", "-o", str(out)]) == 0
    rows = json.loads(out.read_text())["smooth_rows"]
    assert [r["strategy"] for r in rows] == ["none", "optimal"]
    for r in rows:
        t_opt, t_smooth = r["traversal_time"]
        assert t_smooth > t_opt  # smooth costs time, and the table says so
        # the time-optimal torque steps by far more in 1 ms than 2500 N·m/s allows
        assert r["torque_step"][1] <= 100 * 2.5 / min(sc.robots[0].torque_limits) * 1.001
        assert r["torque_step"][0] > 5 * r["torque_step"][1]
    # a scenario with nothing to smooth: one line, exit 2
    assert main(["compare", "paper", "--smooth"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--smooth" in err[0]


def test_smooth_figure_shows_sddot_and_the_limits_use(paper_smooth):
    from colift.output.plot import figures_for

    sc, res, pb = paper_smooth
    doc = json.loads(json.dumps(result_to_dict(res)))
    fig = figures_for(doc)["smooth"]
    a0, a1, a2 = fig.axes[:3]
    np.testing.assert_array_equal(a0.lines[0].get_ydata(), res.sddot_nodes)
    assert "[1/s²]" in a0.get_ylabel() and "limit" in a1.get_ylabel() and "limit" in a2.get_ylabel()
    # the jerk panel's curves are |q⃛|/limit of every joint: their peak is the plan's
    peak = max(float(np.max(line.get_ydata())) for line in a1.lines[:6])
    assert peak == pytest.approx(np.abs(res.qddd).max() / 200.0)
    assert "smooth" not in figures_for(result_to_dict(plan(load_scenario("paper").with_grid(41))))


def test_banded_interior_point_and_highs_end_at_the_same_smooth_plan(paper_smooth, monkeypatch):
    """The sequential LP with every LP by the banded interior point method against the
    same with every LP by HiGHS (the banded solver made to fail, so each LP falls back):
    the same T within T_RTOL (the two solvers may take different optima of one LP where
    it has several, so the iterates differ), and the plan says which solver it used."""
    from colift.topp import banded_lp
    from colift.topp.smooth_lp import T_RTOL, solve_smooth

    sc, res, _ = paper_smooth
    seen = record_smooth_solves(monkeypatch)
    plan(sc, "none", check=False)
    lp, ipm = seen[0]
    assert ipm.fallbacks == 0 and len(ipm.ipm_iterations) == ipm.iterations
    assert "banded interior point" in res.extras["smooth"]["method"]
    assert "HiGHS" not in res.extras["smooth"]["method"]

    def failing(self, *args):
        return banded_lp.BandedLPResult(None, 100, "iteration_limit", (1.0, 1.0, 1.0))

    monkeypatch.setattr(banded_lp.BandedLP, "solve", failing)
    by_highs = solve_smooth(lp)
    assert by_highs.status == "ok"
    assert by_highs.fallbacks == by_highs.iterations
    assert by_highs.T == pytest.approx(ipm.T, rel=T_RTOL)
    fell = plan(sc, "none", check=False)
    n = fell.extras["smooth"]["lp_fallbacks"]
    assert n > 0 and f"HiGHS for {n} of {n} LPs" in fell.extras["smooth"]["method"]


def test_two_arms_with_a_tightening_end_alike_by_either_lp_solver(monkeypatch):
    """`ur5-pair-smooth` ``none`` at 41 points, its jerk limits and 3000 N·m/s on every
    joint, checked and tightened once: every LP by the banded solver, then every LP by
    HiGHS (the banded one made to fail). The same T within T_RTOL (``none``: one optimum
    per LP), each plan's ``method`` and counts say which solver took how many LPs, and
    each plan's jerk and torque rate at the grid points are within each joint's limit
    (× 1 + tolerance), straight from its arrays."""
    from colift.topp import banded_lp
    from colift.topp.smooth_lp import T_RTOL

    sc = load_scenario("ur5-pair-smooth").with_grid(41)
    rob = tuple(dataclasses.replace(r, torque_rate_limits=(3000.0,) * 6) for r in sc.robots)
    sc = dataclasses.replace(sc, robots=rob)
    jerk = np.array([r.jerk_limits for r in sc.robots])[:, None, :]  # (robots, 1, joints)
    by_ipm = plan(sc, "none")

    def failing(self, *args):
        return banded_lp.BandedLPResult(None, 0, "iteration_limit", (1.0, 1.0, 1.0))

    monkeypatch.setattr(banded_lp.BandedLP, "solve", failing)
    by_highs = plan(sc, "none")
    for res in (by_ipm, by_highs):
        assert res.status == "ok", res.message
        assert res.extras["smooth"]["tightenings"] == 1
        assert (np.abs(res.qddd) / jerk).max() <= 1 + sc.planner.tolerance
        assert np.abs(res.tau_dot).max() <= 3000.0 * (1 + sc.planner.tolerance)
    assert by_ipm.traversal_time == pytest.approx(by_highs.traversal_time, rel=T_RTOL)
    a, b = by_ipm.extras["smooth"], by_highs.extras["smooth"]
    assert a["lp_fallbacks"] == 0 and "HiGHS" not in a["method"]
    n = len(b["ipm_iterations"])
    assert n > 0 and b["lp_fallbacks"] == n and f"HiGHS for {n} of {n} LPs" in b["method"]


@pytest.mark.xfail(
    strict=True,
    reason="HiGHS's default feasibility tolerances (1e-7, absolute) are loose for these LPs "
    "(objective ~1e-4 with costs ~1): it stops up to 2e-4 (relative) short of the optimum "
    "the banded solver and HiGHS at 1e-10 agree on (measured on ur10-trio's LPs), so its "
    "path ends elsewhere; tightening them is the fallback's change, not measured at 1001 points",
)
def test_the_highs_fallback_ends_at_the_banded_smooth_optimal_plan(monkeypatch):
    """`trio` ``optimal`` at 41 points, 5000 N·m/s on every joint: every LP by HiGHS (the
    banded solver made to fail) against every LP by the banded solver: the same T within
    T_RTOL. Measured: 0.45526 s by HiGHS against 0.45555 s (+6.5e-4); HiGHS with its
    primal and dual feasibility tolerances at 1e-10 ends at 0.45555 s too (1e-9)."""
    from colift.topp import banded_lp
    from colift.topp.smooth_lp import T_RTOL

    sc = with_smooth(load_scenario("trio").with_grid(41), jerk=None, rate=(5000.0,) * 3)
    by_ipm = plan(sc, "optimal")

    def failing(self, *args):
        return banded_lp.BandedLPResult(None, 0, "iteration_limit", (1.0, 1.0, 1.0))

    monkeypatch.setattr(banded_lp.BandedLP, "solve", failing)
    by_highs = plan(sc, "optimal")
    assert by_ipm.status == by_highs.status == "ok"
    assert by_highs.traversal_time == pytest.approx(by_ipm.traversal_time, rel=T_RTOL)


def test_grid_continuation_ends_where_the_direct_sequential_lp_ends(monkeypatch):
    """At 251 points the sequential LP starts from the plan of every second point (126):
    the same T as the sequential LP from the time-optimal profile (the continuation off)
    within T_RTOL, every limit held, fewer LPs on the fine grid, and the plan says so."""
    import colift.planning.smooth as smooth_mod
    from colift.topp.smooth_lp import T_RTOL

    sc = with_smooth(
        load_scenario("paper").with_grid(251), (200.0,) * 3, PAPER_RATE, smooth_ends=True
    )
    cont = plan(sc, "none")
    info = cont.extras["smooth"]
    assert cont.status == "ok", cont.message
    assert info["coarse_points"] == 126 and "from a plan on 126 of the points" in info["method"]
    monkeypatch.setattr(smooth_mod, "COARSE", 10**9)
    direct = plan(sc, "none")
    assert direct.extras["smooth"]["coarse_points"] is None
    assert cont.traversal_time == pytest.approx(direct.traversal_time, rel=T_RTOL)
    assert info["iterations"] < direct.extras["smooth"]["iterations"]
    assert np.abs(cont.qddd).max() <= 200.0 * (1 + sc.planner.tolerance)
    assert np.abs(cont.tau_dot).max() <= 2500.0 * (1 + sc.planner.tolerance)


def test_a_coarse_plan_that_fails_leaves_the_direct_sequential_lp(monkeypatch):
    """Where the coarse sequential LP finds nothing, the fine one starts from the
    time-optimal profile as without the continuation: the same plan to the bit."""
    import colift.planning.smooth as smooth_mod

    sc = with_smooth(
        load_scenario("paper").with_grid(251), (200.0,) * 3, PAPER_RATE, smooth_ends=True
    )
    real = smooth_mod.solve_smooth
    calls = []

    def failing_coarse(lp, *args):
        calls.append(lp.s.size)
        if lp.s.size < 251:
            return dataclasses.replace(real(lp), status="infeasible", T=np.inf)
        return real(lp, *args)

    monkeypatch.setattr(smooth_mod, "solve_smooth", failing_coarse)
    fell = plan(sc, "none")
    monkeypatch.setattr(smooth_mod, "COARSE", 10**9)
    monkeypatch.setattr(smooth_mod, "solve_smooth", real)
    direct = plan(sc, "none")
    assert calls[0] == 126
    assert fell.extras["smooth"]["coarse_points"] is None
    assert fell.traversal_time == direct.traversal_time


def test_a_fine_lp_that_fails_from_the_coarse_profile_starts_again_from_the_seed(monkeypatch):
    """Where the fine sequential LP from the coarse profile finds nothing, it is solved
    again from the time-optimal profile: the plan is the direct one to the bit, and the
    account lists the LPs of all three sequential LPs."""
    import colift.planning.smooth as smooth_mod

    sc = with_smooth(
        load_scenario("paper").with_grid(251), (200.0,) * 3, PAPER_RATE, smooth_ends=True
    )
    real = smooth_mod.solve_smooth

    def failing_from_coarse(lp, *args):
        sol = real(lp, *args)
        if lp.s.size == 251 and len(args) == 3:  # (warm, x0, trust): from the coarse plan
            return dataclasses.replace(sol, status="infeasible", T=np.inf)
        return sol

    monkeypatch.setattr(smooth_mod, "solve_smooth", failing_from_coarse)
    again = plan(sc, "none")
    monkeypatch.setattr(smooth_mod, "COARSE", 10**9)
    monkeypatch.setattr(smooth_mod, "solve_smooth", real)
    direct = plan(sc, "none")
    assert again.status == "ok"
    assert again.traversal_time == direct.traversal_time
    n_direct = len(direct.extras["smooth"]["ipm_iterations"])
    assert len(again.extras["smooth"]["ipm_iterations"]) > n_direct
