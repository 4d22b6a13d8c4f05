"""``colift export``: the plan sampled in time at a controller rate (issue 12 §1).

Every check is made against something the export does not compute itself: forward
kinematics of the exported ``q`` against the panel path, finite differences in time,
Pinocchio's RNEA and Jacobian on the exported state, the panel's Newton–Euler equations
and the plan's own times ``t(s)``.
"""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import variant

from colift import load_scenario, plan
from colift.cli import main
from colift.output.export import (
    MERGE_S,
    PlanNotFeasibleError,
    csv_columns,
    sample_plan,
    sample_times,
    to_csv,
    to_joint_trajectory,
    to_npz_bytes,
)
from colift.planning.continuous import dense_check
from colift.results.document import result_to_dict
from colift.robots.planar.kinematics import forward_kinematics
from colift.robots.planar.model import TOOL_FRAME, build_model


def _doc(res):
    """The result as ``colift plan --output`` writes it and ``read_result`` reads it."""
    return json.loads(json.dumps(result_to_dict(res)))


@pytest.fixture(scope="module")
def paper_none():
    res = plan(load_scenario("paper"), "none")
    assert res.ok
    return res


@pytest.fixture(scope="module")
def paper_optimal():
    res = plan(load_scenario("paper"), "optimal")
    assert res.ok
    return res


@pytest.fixture(scope="module")
def asym_plans():
    sc = load_scenario("asym")
    out = {st: plan(sc, st) for st in ("none", "fuzzy")}
    assert all(r.ok for r in out.values())
    return out


@pytest.fixture(scope="module")
def coarse():
    """A plan on a coarse grid: several samples per interval at 1 kHz (checked: an
    unchecked plan is not exported, issue 24 §1; refinement tightens the same grid)."""
    sc = load_scenario("paper").with_grid(41)
    res = plan(sc, "none")  # the collocation plan: its motion is defined
    assert res.status == "ok" and res.continuous_check is not None and res.s.size == 41
    return _doc(res)


@pytest.fixture(scope="module")
def result_file(tmp_path_factory, paper_none):
    path = tmp_path_factory.mktemp("export") / "paper.json"
    path.write_text(json.dumps(_doc(paper_none)))
    return path


# --- sample times -------------------------------------------------------------------


@pytest.mark.parametrize("rate", [125.0, 250.0, 500.0, 1000.0, 777.7])
def test_sample_count_is_floor_T_rate_plus_one_plus_the_end_point(paper_none, rate):
    T = paper_none.traversal_time
    tr = sample_plan(_doc(paper_none), rate)
    m = math.floor(T * rate)
    assert T * rate - m > 1e-6  # these rates do not divide T: the end point is extra
    assert tr.samples == m + 2
    np.testing.assert_array_equal(tr.t[:-1], np.arange(m + 1) / rate)
    assert tr.t[-1] == T


def test_sample_count_when_T_rate_is_an_integer(paper_none):
    T = paper_none.traversal_time
    for m in (300, 367, 1000):
        rate = m / T  # T·rate = m up to rounding: the last i/rate sample *is* the end point
        t = sample_times(T, rate)
        assert t.size == m + 1, (m, t.size)
        assert t[-1] == T and abs(t[-2] - (m - 1) / rate) < 1e-15
    # within the merge window (T a fraction of a nanosecond past m/rate) it still is;
    # just beyond it the end point is a sample of its own
    t = sample_times(T, 300 / (T - 0.5 * MERGE_S))
    assert t.size == 301 and t[-1] == T
    t = sample_times(T, 300 / (T - 3 * MERGE_S))
    assert t.size == 302 and t[-1] == T and T - t[-2] > 2 * MERGE_S


def test_first_and_last_samples_are_the_path_ends(paper_none, paper_optimal):
    for res in (paper_none, paper_optimal):
        tr = sample_plan(_doc(res), 500)
        assert tr.t[0] == 0.0 and tr.s[0] == 0.0 and tr.sdot[0] == 0.0
        assert tr.t[-1] == res.traversal_time and tr.s[-1] == 1.0
        assert tr.sdot[-1] < 1e-6 * tr.sdot.max()  # rest to rest
        assert np.all(np.diff(tr.t) > 0)
        assert np.all(np.diff(tr.s) > 0)  # s(t) strictly increasing
        np.testing.assert_allclose(
            tr.panel[[0, -1]], res.scenario.path.waypoints, rtol=0, atol=1e-15
        )


def test_s_of_t_follows_the_plan_times(paper_none):
    """Inverting the export: the time at which the plan reaches each exported ``s``.

    On interval ``k`` with ``ṡ²`` linear in ``s`` the plan's own time is
    ``t_k + 2(s − s_k)/(ṡ_k + ṡ(s))`` (the trapezoid-in-ṡ rule of ``t``).
    """
    doc = _doc(paper_none)
    s, sd, t, u = (np.asarray(doc[k]) for k in ("s", "sdot", "t", "sddot"))
    tr = sample_plan(doc, 1000)
    k = np.clip(np.searchsorted(s, tr.s, side="right") - 1, 0, s.size - 2)
    sd_s = np.sqrt(np.maximum(sd[k] ** 2 + 2 * u[k] * (tr.s - s[k]), 0.0))
    t_of_s = t[k] + 2 * (tr.s - s[k]) / np.maximum(sd[k] + sd_s, 1e-300)
    np.testing.assert_allclose(t_of_s, tr.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr.sdot, sd_s, rtol=1e-9, atol=1e-9)


# --- the motion ---------------------------------------------------------------------


def _rot(theta, p):
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([c * p[0] - s * p[1], s * p[0] + c * p[1]], axis=-1)


@pytest.mark.parametrize("which", ["paper", "asym"])
def test_q_is_the_inverse_kinematics_of_the_panel_path(which, paper_none, asym_plans):
    res = paper_none if which == "paper" else asym_plans["none"]
    sc = res.scenario
    tr = sample_plan(_doc(res), 500)
    start, end = (np.asarray(w) for w in sc.path.waypoints)  # a line path
    assert sc.path.kind == "line"
    panel = start + tr.s[:, None] * (end - start)
    np.testing.assert_allclose(tr.panel, panel, rtol=0, atol=1e-12)
    for i, rob in enumerate(sc.robots):
        tool = forward_kinematics(rob, tr.q[i])[:, 3]  # (M, 2)
        grasp = panel[:, :2] + _rot(panel[:, 2], np.asarray(rob.grasp))
        np.testing.assert_allclose(tool, grasp, rtol=0, atol=1e-9)
        phi = tr.q[i].sum(axis=1) - (panel[:, 2] + rob.grasp_angle)
        np.testing.assert_allclose(np.angle(np.exp(1j * phi)), 0.0, rtol=0, atol=1e-9)


def _smooth_stencils(doc, tr, dt, jump=0.05):
    """Interior samples whose stencil ``[t − dt, t + dt]`` crosses no grid point where
    ``s̈`` jumps by more than ``jump`` of its range (a central difference is off by
    ``O(dt·Δs̈)`` there, e.g. at a bang-bang switch)."""
    t, u = np.asarray(doc["t"]), np.asarray(doc["sddot"])
    big = t[1:-1][np.abs(np.diff(u)) > jump * np.ptp(u)]  # nodes 1 … N − 2
    i = np.arange(1, tr.samples - 2)  # uniform spacing on both sides (not the end point)
    lo = np.searchsorted(big, tr.t[i] - dt, side="left")
    hi = np.searchsorted(big, tr.t[i] + dt, side="right")
    return i[lo == hi]


def test_qd_and_sdot_match_finite_differences_in_time(paper_none):
    doc = _doc(paper_none)
    tr = sample_plan(doc, 1000)
    dt = 1e-3
    i = _smooth_stencils(doc, tr, dt)
    assert i.size > 0.95 * tr.samples
    fd_s = (tr.s[i + 1] - tr.s[i - 1]) / (2 * dt)
    np.testing.assert_allclose(fd_s, tr.sdot[i], rtol=0, atol=1e-4 * tr.sdot.max())
    fd_q = (tr.q[:, i + 1] - tr.q[:, i - 1]) / (2 * dt)
    scale = np.abs(tr.qd).max(axis=1, keepdims=True)
    err = np.abs(fd_q - tr.qd[:, i]) / scale
    assert err.max() < 1e-3, err.max()


def test_qdd_matches_finite_differences_of_qd_inside_intervals(coarse):
    tr = sample_plan(coarse, 1000)
    s = np.asarray(coarse["s"])
    k = np.clip(np.searchsorted(s, tr.s, side="right") - 1, 0, s.size - 2)
    dt = 1e-3
    i = np.arange(1, tr.samples - 2)
    same = (k[i - 1] == k[i]) & (k[i + 1] == k[i])  # s̈ is constant over the stencil
    i = i[same]
    assert i.size > 0.5 * tr.samples
    fd = (tr.qd[:, i + 1] - tr.qd[:, i - 1]) / (2 * dt)
    scale = np.abs(tr.qdd).max(axis=1, keepdims=True)
    err = np.abs(fd - tr.qdd[:, i]) / scale
    assert err.max() < 1e-3, err.max()
    np.testing.assert_allclose(tr.sddot, np.asarray(coarse["sddot"])[k], rtol=0, atol=0)


def _rnea_torques(sc, tr):
    """``τ = RNEA(q, q̇, q̈) + R_visc q̇ + J(q)ᵀ F`` by Pinocchio on the exported state."""
    out = np.empty_like(tr.tau)
    for i, rob in enumerate(sc.robots):
        model = build_model(rob, sc.gravity)
        data = model.createData()
        fid = model.getFrameId(TOOL_FRAME)
        fr = np.asarray(rob.friction)
        for m in range(tr.samples):
            q, v, a = tr.q[i, m], tr.qd[i, m], tr.qdd[i, m]
            tau = pin.rnea(model, data, q, v, a).copy()
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            J6 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            J = J6[[0, 1, 5]]  # (vx, vy, ωz)
            out[i, m] = tau + fr * v + J.T @ tr.wrench[i, m]
    return out


@pytest.mark.parametrize("which", ["paper_none", "paper_optimal", "asym_none"])
def test_torques_match_independent_inverse_dynamics(which, request, asym_plans):
    res = asym_plans["none"] if which == "asym_none" else request.getfixturevalue(which)
    sc = res.scenario
    tr = sample_plan(_doc(res), 250)
    ref = _rnea_torques(sc, tr)
    U = np.asarray([r.torque_limits for r in sc.robots])[:, None, :]
    np.testing.assert_allclose(tr.tau / U, ref / U, rtol=0, atol=1e-9)


@pytest.mark.parametrize("which", ["paper_none", "paper_optimal"])
def test_wrenches_carry_the_panel_and_the_internal_part_is_internal(which, request):
    """Σ forces = m(a + g e_y) and Σ moments about the COM = I θ̈, with the panel's
    acceleration ``X′s̈ + X″ṡ²`` of a line path; the internal part sums to zero."""
    res = request.getfixturevalue(which)
    sc = res.scenario
    tr = sample_plan(_doc(res), 500)
    start, end = (np.asarray(w) for w in sc.path.waypoints)
    acc = (end - start)[None, :] * tr.sddot[:, None]  # X″ = 0 on a line
    need = np.column_stack(
        [sc.mass * acc[:, 0], sc.mass * (acc[:, 1] + sc.gravity), sc.inertia * acc[:, 2]]
    )

    def resultant(F):  # (n, M, 3) -> (M, 3): force sum and moment about the COM
        tot = np.zeros((tr.samples, 3))
        for i, rob in enumerate(sc.robots):
            r = _rot(tr.panel[:, 2], np.asarray(rob.grasp))
            tot[:, :2] += F[i, :, :2]
            tot[:, 2] += r[:, 0] * F[i, :, 1] - r[:, 1] * F[i, :, 0] + F[i, :, 2]
        return tot

    np.testing.assert_allclose(resultant(tr.wrench), need, rtol=0, atol=1e-9 * sc.mass * 10)
    np.testing.assert_allclose(resultant(tr.internal), 0.0, rtol=0, atol=1e-8)
    doc = _doc(res)
    names = [r.name for r in sc.robots]
    first = np.array([doc["internal_wrenches"][n][0] for n in names])
    last = np.array([doc["internal_wrenches_end"][n][-1] for n in names])
    np.testing.assert_allclose(tr.internal[:, 0], first, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr.internal[:, -1], last, rtol=0, atol=1e-9)


@pytest.mark.parametrize("strategy", ["none", "fuzzy"])
def test_exported_torques_stay_within_limits(asym_plans, strategy):
    """asym none/fuzzy pass the continuous check with a ratio below 1: so does the export."""
    res = asym_plans[strategy]
    assert res.continuous_check.max_ratio < 1.0
    for rate in (125, 500, 1000):
        tr = sample_plan(_doc(res), rate)
        U = np.asarray([r.torque_limits for r in res.scenario.robots])[:, None, :]
        assert np.all(np.abs(tr.tau) <= U * (1 + 1e-6))


def test_exported_torque_ratio_is_bounded_by_the_dense_check(paper_none):
    """paper/none touches its limits (ratio 1 + ~2e-4 between grid points, inside the
    planner's tolerance): the export is a subset of the continuum the checks sample."""
    res = paper_none
    dense, _, _ = dense_check(res, 20)
    U = np.asarray([r.torque_limits for r in res.scenario.robots])[:, None, :]
    for rate in (500, 1000):
        ratio = float((np.abs(sample_plan(res, rate).tau) / U).max())
        assert ratio <= dense * (1 + 1e-6), (ratio, dense)
        assert ratio <= 1 + res.scenario.planner.tolerance


def test_plan_result_and_document_give_the_same_trajectory(paper_optimal):
    a = sample_plan(paper_optimal, 500)
    b = sample_plan(_doc(paper_optimal), 500)
    for name in ("t", "s", "sdot", "q", "qd", "qdd", "tau", "wrench", "internal", "panel"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-9)


def test_schema_1_documents(paper_none, paper_optimal):
    """Without ``internal_wrenches_end`` none/fuzzy use the next node's (exact for them);
    an optimal plan is refused, naming the key."""
    doc = _doc(paper_none)
    old = {k: v for k, v in doc.items() if k != "internal_wrenches_end"}
    np.testing.assert_allclose(
        sample_plan(old, 500).tau, sample_plan(doc, 500).tau, rtol=0, atol=1e-9
    )
    doc = _doc(paper_optimal)
    del doc["internal_wrenches_end"]
    with pytest.raises(Exception, match="internal_wrenches_end"):
        sample_plan(doc, 500)


# --- the files ----------------------------------------------------------------------


def test_csv_header_rows_and_values(paper_none):
    tr = sample_plan(paper_none, 500)
    text = to_csv(tr)
    lines = text.splitlines()
    head = lines[0].split(",")
    assert head[:3] == ["t", "s", "sdot"]
    assert head[3:7] == ["left.joint1.q", "left.joint1.qd", "left.joint1.qdd", "left.joint1.tau"]
    assert head[-3:] == ["panel.x", "panel.y", "panel.theta"]
    assert len(head) == 3 + 2 * 3 * 4 + 3 == len(set(head)) and head == csv_columns(tr)
    assert len(lines) == 1 + tr.samples
    data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    col = {h: data[:, j] for j, h in enumerate(head)}
    np.testing.assert_array_equal(col["t"], tr.t)  # 17 digits: exact round trip
    np.testing.assert_array_equal(col["right.joint3.tau"], tr.tau[1, :, 2])
    np.testing.assert_array_equal(col["left.joint2.qdd"], tr.qdd[0, :, 1])
    np.testing.assert_array_equal(col["panel.theta"], tr.panel[:, 2])


def test_npz_keys_and_arrays(paper_none):
    tr = sample_plan(paper_none, 500)
    with np.load(io.BytesIO(to_npz_bytes(tr)), allow_pickle=False) as z:
        assert set(z.files) == {
            "t", "s", "sdot", "sddot", "q", "qd", "qdd", "tau", "wrench", "internal",
            "panel", "robots", "joint_names", "rate_hz", "traversal_time",
        }  # fmt: skip
        for k in ("t", "s", "sdot", "q", "qd", "qdd", "tau", "panel"):
            np.testing.assert_array_equal(z[k], getattr(tr, k))
        assert z["q"].shape == (2, tr.samples, 3) and z["panel"].shape == (tr.samples, 3)
        assert z["robots"].tolist() == ["left", "right"]
        assert z["joint_names"][1].tolist() == ["right.joint1", "right.joint2", "right.joint3"]
        assert float(z["rate_hz"]) == 500.0


def test_joint_trajectory_document(paper_none):
    tr = sample_plan(paper_none, 500)
    doc = json.loads(json.dumps(to_joint_trajectory(tr)))
    assert doc["format"] == "colift JointTrajectory" and doc["rate_hz"] == 500.0
    assert [t["robot"] for t in doc["trajectories"]] == ["left", "right"]
    for i, traj in enumerate(doc["trajectories"]):
        assert set(traj) == {"robot", "joint_names", "points"}
        assert traj["joint_names"] == [f"{traj['robot']}.joint{j}" for j in (1, 2, 3)]
        assert len(traj["points"]) == tr.samples
        for key, attr in (
            ("positions", "q"),
            ("velocities", "qd"),
            ("accelerations", "qdd"),
            ("effort", "tau"),
        ):
            np.testing.assert_array_equal([p[key] for p in traj["points"]], getattr(tr, attr)[i])
        stamps = [p["time_from_start"] for p in traj["points"]]
        assert all(set(d) == {"sec", "nanosec"} for d in stamps)
        assert all(isinstance(d["sec"], int) and 0 <= d["nanosec"] < 10**9 for d in stamps)
        ns = np.array([d["sec"] * 10**9 + d["nanosec"] for d in stamps])
        assert np.all(np.diff(ns) > 0)
        np.testing.assert_allclose(ns * 1e-9, tr.t, rtol=0, atol=0.6e-9)


def test_json_file_is_the_joint_trajectory_document(paper_optimal):
    from colift.output.export import encode

    tr = sample_plan(paper_optimal, 125)
    assert json.loads(encode(tr, "json")) == json.loads(json.dumps(to_joint_trajectory(tr)))


def test_time_from_start_never_rounds_to_a_full_second():
    from colift.output.export import _duration

    assert _duration(0.9999999999) == {"sec": 1, "nanosec": 0}
    assert _duration(1.9999999996) == {"sec": 2, "nanosec": 0}
    assert _duration(2.0000000004) == {"sec": 2, "nanosec": 0}
    assert _duration(0.0) == {"sec": 0, "nanosec": 0}
    assert _duration(0.7330477592) == {"sec": 0, "nanosec": 733047759}


# --- the command ----------------------------------------------------------------------


@pytest.mark.parametrize("ext", ["csv", "npz", "json"])
def test_cli_writes_each_format(result_file, tmp_path, capsys, ext):
    out = tmp_path / f"traj.{ext}"
    assert main(["export", str(result_file), "--rate", "250", "--out", str(out)]) == 0
    assert "samples at 250 Hz" in capsys.readouterr().out
    T = json.loads(result_file.read_text())["traversal_time"]
    M = math.floor(T * 250) + 2
    if ext == "csv":
        assert len(out.read_text().splitlines()) == 1 + M
    elif ext == "npz":
        with np.load(out) as z:
            assert z["t"].shape == (M,) and z["t"][-1] == T
    else:
        assert len(json.loads(out.read_text())["trajectories"][0]["points"]) == M
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temp file left


def test_cli_default_rate_is_500(result_file, tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["export", str(result_file), "--out", str(out)]) == 0
    assert "at 500 Hz" in capsys.readouterr().out


def _one_line_error(capsys, *words):
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize("name", ["t.txt", "t", "t.csv.gz", "t.NPY"])
def test_cli_bad_extension(result_file, tmp_path, capsys, name):
    out = tmp_path / name
    assert main(["export", str(result_file), "--out", str(out)]) == 2
    _one_line_error(capsys, "--out", ".csv")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("rate", ["0", "-1", "nan", "inf", "-inf", "1e9", "fast", "100000.5"])
def test_cli_bad_rate(result_file, tmp_path, capsys, rate):
    out = tmp_path / "t.csv"
    assert main(["export", str(result_file), f"--rate={rate}", "--out", str(out)]) == 2
    _one_line_error(capsys, "--rate", rate)
    assert not any(tmp_path.iterdir())


def test_cli_too_many_samples(result_file, tmp_path, capsys, monkeypatch):
    import colift.output.export as ex

    monkeypatch.setattr(ex, "MAX_SAMPLES", 100)
    out = tmp_path / "t.npz"
    assert main(["export", str(result_file), "--rate", "1000", "--out", str(out)]) == 2
    _one_line_error(capsys, "--rate", "1000 Hz", "limit 100")
    assert not any(tmp_path.iterdir())


def test_cli_unwritable_out_is_refused_before_any_work(result_file, tmp_path, capsys):
    out = tmp_path / "missing" / "t.csv"
    assert main(["export", str(result_file), "--out", str(out)]) == 2
    _one_line_error(capsys, "--out", "does not exist")


def test_cli_infeasible_result_exits_1(tmp_path, capsys):
    from colift import scenario_from_dict

    bad = plan(scenario_from_dict(variant(**{"planner.start_speed": 50.0})).with_grid(51))
    assert bad.status == "infeasible"
    src = tmp_path / "bad.json"
    src.write_text(json.dumps(_doc(bad)))
    out = tmp_path / "t.csv"
    assert main(["export", str(src), "--out", str(out)]) == 1
    _one_line_error(capsys, "infeasible", "feasible")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.json"]
    with pytest.raises(PlanNotFeasibleError):
        sample_plan(bad, 500)


def test_cli_limits_exceeded_result_exits_1(result_file, tmp_path, capsys):
    doc = json.loads(result_file.read_text())
    doc["status"] = "limits_exceeded"
    doc["continuous_check"]["passed"] = False  # (the status its own check gives)
    src = tmp_path / "x.json"
    src.write_text(json.dumps(doc))
    out = tmp_path / "t.json"
    assert main(["export", str(src), "--out", str(out)]) == 1
    _one_line_error(capsys, "limits_exceeded")
    assert not out.exists()


def test_cli_missing_result(tmp_path, capsys):
    assert main(["export", str(tmp_path / "nope.json"), "--out", str(tmp_path / "t.csv")]) == 2
    _one_line_error(capsys, "cannot read")
    assert not (Path(tmp_path) / "t.csv").exists()


def test_format_option_writes_to_stdout_and_keeps_the_note_off_it(result_file):
    """`--format csv --out /dev/stdout`: the data is the whole of stdout (the note goes
    to stderr), so `colift export … | consumer` works."""
    import subprocess
    import sys

    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "colift.cli",
            "export",
            str(result_file),
            "--out",
            "/dev/stdout",
            "--format",
            "csv",
            "--rate",
            "125",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("t,s,sdot,") and "wrote" not in proc.stdout
    T = json.loads(Path(result_file).read_text())["traversal_time"]
    assert len(lines) - 1 == len(sample_times(T, 125.0))
    assert "wrote /dev/stdout" in proc.stderr


def test_format_option_refuses_an_unknown_format(result_file, tmp_path, capsys):
    out = tmp_path / "x.csv"
    assert main(["export", str(result_file), "--out", str(out), "--format", "xml"]) == 2
    assert "--format" in capsys.readouterr().err and not out.exists()


def test_chunked_sampling_is_the_same_motion_to_the_last_sample(paper_none, monkeypatch):
    """15 times in chunks of 7 (the last chunk a single sample) give the arrays of one
    chunk, every sample included."""
    import colift.output.export as ex

    ts = np.linspace(0.0, paper_none.traversal_time, 15)
    whole = ex.sample_at(paper_none, ts)
    monkeypatch.setattr(ex, "CHUNK", 7)
    parts = ex.sample_at(paper_none, ts)
    for name in ("sdot", "sddot", "q", "qd", "qdd", "tau", "wrench", "internal"):
        a, b = getattr(whole, name), getattr(parts, name)
        assert a.shape == b.shape, name
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12, err_msg=name)
