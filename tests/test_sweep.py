"""``colift sweep`` and :mod:`colift.study` (issue 22): rows against independent plans,
a sweep on a two-worker LocalCluster, resume after an interrupted run, failing points,
bad FIELD/SPEC in one line."""

from __future__ import annotations

import dataclasses
import os
import re
import tempfile

import numpy as np
import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import colift
from colift.cli import main
from colift.errors import ScenarioError, UnreachablePoseError
from colift.scenario import load_scenario
from colift.study import run as study_run
from colift.study.cluster import dask_client
from colift.study.paths import document_of, field_kind, field_value, scenario_with
from colift.study.run import batch_size, prepare, run_sweep
from colift.study.specs import parse_vary, sweep_points

GRID = 61  # small: every plan here takes milliseconds


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper").with_grid(GRID)


@pytest.fixture(scope="module")
def cluster_address():
    """One two-worker LocalCluster for the module (colift's own, scratch space removed)."""
    import colift.study.cluster as cluster

    made: list[str] = []  # (other test processes make and remove their own meanwhile)
    real = tempfile.mkdtemp

    def mkdtemp(*a, **k):
        path = real(*a, **k)
        if os.path.basename(path).startswith("colift-dask-"):  # (not dask's own)
            made.append(path)
        return path

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(cluster.tempfile, "mkdtemp", mkdtemp)
        with dask_client(2) as client:
            assert len(made) == 1 and os.path.isdir(made[0])  # its scratch directory
            assert os.path.basename(made[0]) in _scratch_dirs()
            yield client.scheduler.address
    assert not os.path.exists(made[0])  # and it is gone


def _scratch_dirs() -> set[str]:
    return {d for d in os.listdir(tempfile.gettempdir()) if d.startswith("colift-dask-")}


def _moved(sc, mass, x):
    """``sc`` with the panel's mass and the right robot's base x, built without the
    sweep's document paths."""
    left, right = sc.robots
    right = dataclasses.replace(right, base=(x, right.base[1]))
    return dataclasses.replace(sc, mass=mass, robots=(left, right))


def _rows(path):
    return pq.read_table(path).to_pylist()


def _without_time(rows):
    return [{k: v for k, v in r.items() if k != "plan_time"} for r in rows]


# ---------------------------------------------------------------- the field paths


def test_an_integer_field_stays_an_integer(paper, tmp_path) -> None:
    sc = scenario_with(paper, {"grid.points": 41.0})
    assert sc.grid_points == 41 and type(sc.grid_points) is int
    out = tmp_path / "g.parquet"
    run_sweep(prepare(paper, [parse_vary("grid.points=41,51")], ["none"]), out)
    table = pq.read_table(out)
    assert str(table.schema.field("grid.points").type) == "int64"
    for r in table.to_pylist():
        want = colift.plan(paper.with_grid(r["grid.points"]), "none").traversal_time
        assert r["traversal_time"] == want


def test_a_path_names_a_robot_by_name_or_index(paper) -> None:
    doc = document_of(paper)
    assert field_value(doc, "robots.right.base.0") == 2.4
    assert field_value(doc, "robots.1.base.0") == 2.4
    assert field_value(doc, "robots.left.grasp.0") == -0.5
    assert field_value(doc, "grid.points") == GRID
    moved = scenario_with(paper, {"robots.right.base.0": 2.1, "object.mass": 12.0})
    assert moved.robots[1].base == (2.1, 0.0) and moved.mass == 12.0
    assert moved.robots[0] == paper.robots[0]  # nothing else moved


def test_field_kinds() -> None:
    assert field_kind("object.mass") == "payload"
    assert field_kind("object.inertia.0.0") == "payload"
    assert field_kind("limits.internal_force") == "settings"
    assert field_kind("object.com.0") == "geometry"  # the COM moves the grasp loads
    assert field_kind("robots.right.base.0") == "geometry"


# ---------------------------------------------------------------- the points


def test_a_grid_product_runs_the_last_axis_fastest() -> None:
    pts = sweep_points([parse_vary("a=1:3:3"), parse_vary("b=10,20")])
    assert pts.tolist() == [[1, 10], [1, 20], [2, 10], [2, 20], [3, 10], [3, 20]]


@pytest.mark.parametrize("method", ["sobol", "lhs"])
def test_samples_fill_each_range_one_point_per_stratum(method) -> None:
    axes = [parse_vary("a=2:4"), parse_vary("b=-1:1")]
    pts = sweep_points(axes, samples=16, method=method, seed=3)
    assert pts.shape == (16, 2)
    for j, (lo, hi) in enumerate([(2, 4), (-1, 1)]):
        # Latin hypercube and a scrambled Sobol' set of 2^k points both put exactly one
        # point in each of the 16 equal strata of every axis
        strata = np.floor((pts[:, j] - lo) / (hi - lo) * 16).astype(int)
        assert sorted(strata.tolist()) == list(range(16))
    assert np.array_equal(pts, sweep_points(axes, samples=16, method=method, seed=3))
    assert not np.array_equal(pts, sweep_points(axes, samples=16, method=method, seed=4))


def test_batches_hold_half_a_second_yet_four_tasks_per_worker() -> None:
    assert batch_size(0.01, 10_000, 2) == 50  # 0.5 s of 10 ms points
    assert batch_size(0.01, 100, 2) == 13  # ceil(100 / 8): every worker gets 4 tasks
    assert batch_size(2.0, 100, 2) == 1


# ---------------------------------------------------------------- the rows


@pytest.fixture(scope="module")
def serial_rows(paper, tmp_path_factory):
    """A 2 x 2 sweep, serially: the right base x (geometry) and the mass (payload)."""
    out = tmp_path_factory.mktemp("serial") / "rows.parquet"
    axes = [parse_vary("robots.right.base.0=2.3,2.5"), parse_vary("object.mass=15,25")]
    # one task of all four points: the second mass of each base reuses its geometry
    summary = run_sweep(prepare(paper, axes, ["none", "optimal"]), out, workers=0, batch=4)
    assert (summary.points, summary.rows, summary.skipped, summary.tasks) == (4, 8, 0, 1)
    return _rows(out)


def test_rows_equal_independent_plans(paper, serial_rows) -> None:
    assert len(serial_rows) == 8
    for r in serial_rows:
        sc = _moved(paper, r["object.mass"], r["robots.right.base.0"])
        res = colift.plan(sc, r["strategy"])
        assert r["status"] == res.status == "ok"
        # bit for bit: the reused geometry (with_payload) is the geometry rebuilt
        assert r["traversal_time"] == res.traversal_time
        U = np.array([rob.torque_limits for rob in sc.robots])[:, None, :]
        use = np.abs(res.torques) / U
        assert r["peak_torque_use"] == pytest.approx(100 * use.max(), rel=1e-12)
        fx_fy = np.abs(res.internal[:, :, :2]).max()  # (fx, fy, n) of the planar panel
        assert r["max_internal_force"] == pytest.approx(fx_fy, rel=1e-12)
        at_limit = [
            f"{rob.name}.joint{j + 1}"
            for i, rob in enumerate(sc.robots)
            for j in range(3)
            if use[i, :, j].max() >= 1 - 1e-6
        ]
        assert r["binding_joint"] == ", ".join(at_limit)
        assert r["min_clearance"] == res.clearance.min  # the plan's own check, not a copy
        assert r["peak_velocity_use"] is None
        assert r["plan_time"] > 0


def test_rows_come_in_point_then_strategy_order(serial_rows) -> None:
    keys = [(r["point"], r["strategy"]) for r in serial_rows]
    assert keys == [(p, s) for p in range(4) for s in ("none", "optimal")]
    # point 1 is (2.3, 25): the last axis runs fastest
    assert (serial_rows[2]["robots.right.base.0"], serial_rows[2]["object.mass"]) == (2.3, 25.0)


def test_a_settings_field_reuses_the_problem_yet_plans_its_own_limit(paper, tmp_path) -> None:
    out = tmp_path / "f.parquet"
    prep = prepare(paper, [parse_vary("limits.internal_force=50,inf")], ["optimal"])
    run_sweep(prep, out, batch=2)  # one task: the second point reuses the first's problem
    rows = _rows(out)
    for r in rows:
        want = colift.plan(paper.with_limits(internal_force=r["limits.internal_force"]), "optimal")
        assert r["traversal_time"] == want.traversal_time
    assert rows[0]["max_internal_force"] <= 50 * (1 + 1e-6) < rows[1]["max_internal_force"]


def test_a_failing_point_is_a_row(paper, tmp_path) -> None:
    out = tmp_path / "fail.parquet"
    prep = prepare(paper, [parse_vary("robots.right.base.0=2.4,9.0")], ["none", "optimal"])
    summary = run_sweep(prep, out)
    rows = _rows(out)
    assert summary.failed == 2 and len(rows) == 4
    with pytest.raises(UnreachablePoseError) as exc:
        colift.plan(_moved(paper, paper.mass, 9.0), "none")
    for r in rows[2:]:
        assert r["status"] == "unreachable" and r["traversal_time"] is None
        assert r["message"] == f"UnreachablePoseError: {exc.value}"
    assert [r["status"] for r in rows[:2]] == ["ok", "ok"]


def test_an_infeasible_profile_is_a_row_with_its_reason(paper, tmp_path) -> None:
    out = tmp_path / "heavy.parquet"
    run_sweep(prepare(paper, [parse_vary("object.mass=40")], ["none"]), out)
    [row] = _rows(out)
    res = colift.plan(dataclasses.replace(paper, mass=40.0), "none")
    assert row["status"] == res.status == "infeasible"
    assert row["message"] == res.message and row["peak_torque_use"] is None


# ---------------------------------------------------------------- resume, Dask


def test_resume_after_an_interrupted_run_gives_the_same_rows(
    paper, serial_rows, tmp_path, monkeypatch
) -> None:
    out = tmp_path / "resumed.parquet"
    axes = [parse_vary("robots.right.base.0=2.3,2.5"), parse_vary("object.mass=15,25")]
    prep = prepare(paper, axes, ["none", "optimal"])
    real, calls = study_run.plan_batch, []

    def interrupted(spec, batch):
        calls.append(batch)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(spec, batch)

    monkeypatch.setattr(study_run, "plan_batch", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(prep, out, batch=1)
    partial = _rows(out)  # a valid file of the two points done
    assert len(partial) == 4
    assert [p.name for p in tmp_path.iterdir()] == ["resumed.parquet"]  # no temp file
    monkeypatch.setattr(study_run, "plan_batch", real)
    summary = run_sweep(prep, out, resume=True)
    assert (summary.skipped, summary.planned) == (2, 2)
    assert _without_time(_rows(out)) == _without_time(serial_rows)


def test_resume_refuses_a_file_of_other_fields(paper, serial_rows, tmp_path) -> None:
    out = tmp_path / "other.parquet"
    run_sweep(prepare(paper, [parse_vary("object.mass=15")], ["none"]), out)
    prep = prepare(paper, [parse_vary("robots.right.base.0=2.3")], ["none"])
    with pytest.raises(colift.ColiftError, match="varies"):
        run_sweep(prep, out, resume=True)


def test_a_sweep_on_a_two_worker_cluster_equals_the_serial_one(
    paper, serial_rows, cluster_address, tmp_path
) -> None:
    out = tmp_path / "dask.parquet"
    axes = [parse_vary("robots.right.base.0=2.3,2.5"), parse_vary("object.mass=15,25")]
    summary = run_sweep(
        prepare(paper, axes, ["none", "optimal"]), out, scheduler=cluster_address, batch=1
    )
    assert summary.tasks == 4 and summary.rows == 8
    assert _without_time(_rows(out)) == _without_time(serial_rows)


def test_an_unreachable_scheduler_is_one_line() -> None:
    with pytest.raises(colift.ColiftError, match="--scheduler 'tcp://127.0.0.1:9'"):
        with dask_client(0, "tcp://127.0.0.1:9", timeout=1.0):
            pass


# ---------------------------------------------------------------- the CLI


def test_cli_workers_reach_the_local_cluster(paper, tmp_path, capsys, monkeypatch) -> None:
    """``--workers N`` asks for a LocalCluster of N (here: planned in process instead,
    the cluster itself is the module's fixture's)."""
    asked = []

    def fake(spec, batches, workers, scheduler):
        asked.append((workers, scheduler))
        return [study_run.plan_batch(spec, b) for b in batches]

    monkeypatch.setattr(study_run, "dask_batches", fake)
    out = tmp_path / "cli.parquet"
    argv = ["sweep", "paper", "--grid", str(GRID), "--vary", "object.mass=15,20,25"]
    assert main([*argv, "--workers", "3", "--out", str(out)]) == 0
    assert "3 points x 1 strategies (none) on 3 local workers" in capsys.readouterr().out
    assert asked == [(3, None)]
    rows = _rows(out)
    assert [r["object.mass"] for r in rows] == [15.0, 20.0, 25.0]
    assert rows[1]["traversal_time"] == colift.plan(paper, "none").traversal_time
    asked.clear()
    assert main([*argv, "--workers", "0", "--out", str(out)]) == 0
    assert asked == []  # --workers 0: no Dask at all
    assert os.listdir(tmp_path) == ["cli.parquet"]


@pytest.mark.parametrize(
    ("vary", "extra", "needle"),
    [
        ("objet.mass=1:2:3", [], "objet.mass: no field 'objet' in the scenario"),
        ("robots.middle.base.0=1,2", [], "no robot named 'middle' (robots: left, right)"),
        ("robots.right.base.7=1,2", [], "index 7 is out of range: robots.right.base has 2"),
        ("robots.right.base=1,2", [], "robots.right.base: is list [2.4, 0.0], not a number"),
        ("object.mass=a:b:3", [], "object.mass: lo must be a number, got 'a'"),
        ("object.mass=1:2", [], "object.mass: a range lo:hi needs --samples N"),
        ("object.mass=1:2:3", ["--samples", "8"], "object.mass: with --samples every --vary"),
        ("object.mass=-1:5:3", [], "object.mass: must be positive, got -1.0"),
        ("grid.points=10.5,20", [], "grid.points: holds an integer; the value 10.5 is not one"),
        ("object.mass", [], "--vary: expected FIELD=SPEC"),
        ("name=1,2", [], "name: is str 'paper', not a number"),
    ],
)
def test_cli_bad_field_or_spec_is_one_line(tmp_path, capsys, vary, extra, needle) -> None:
    out = tmp_path / "never.parquet"
    code = main(["sweep", "paper", "--vary", vary, *extra, "--workers", "0", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("colift: error: ") and err.count("\n") == 1, err
    assert needle in err, err
    assert not out.exists()


def test_cli_bad_strategy_and_workers(tmp_path, capsys) -> None:
    out = str(tmp_path / "x.parquet")
    base = ["sweep", "paper", "--vary", "object.mass=15", "--out", out]
    assert main([*base, "--strategy", "none,fast"]) == 2
    assert "unknown strategy 'fast'" in capsys.readouterr().err
    assert main([*base, "--workers", "-1"]) == 2
    assert "--workers: expected 0 or more, got -1" in capsys.readouterr().err
    assert not os.path.exists(out)


def test_an_extreme_value_is_checked_before_any_plan(paper) -> None:
    with pytest.raises(ScenarioError, match="grid.points"):
        prepare(paper, [parse_vary("grid.points=2,11")])


def test_too_many_rows_are_refused_up_front(paper, monkeypatch) -> None:
    monkeypatch.setattr(study_run, "MAX_ROWS", 5)
    with pytest.raises(ScenarioError, match="3 points x 2 strategies = 6 rows, more than the 5"):
        prepare(paper, [parse_vary("object.mass=10:20:3")], ["none", "optimal"])


def test_payload_points_share_one_geometry(paper, tmp_path, monkeypatch) -> None:
    """2 bases x 3 masses, the mass varying slowest: two geometries are built, not six
    (the points are ordered so that a geometry's points meet), and one per point when
    a geometry field varies alone."""
    from colift.study import point as study_point

    built = []
    real = study_point.build_problem

    def counting(sc, *a, **k):
        built.append((sc.robots[1].base[0], sc.mass))
        return real(sc, *a, **k)

    monkeypatch.setattr(study_point, "build_problem", counting)
    axes = [parse_vary("object.mass=15,20,25"), parse_vary("robots.right.base.0=2.3,2.5")]
    run_sweep(prepare(paper, axes, ["none"]), tmp_path / "m.parquet", batch=6)
    assert [b[0] for b in built] == [2.3, 2.5]
    built.clear()
    run_sweep(prepare(paper, axes[1:], ["none"]), tmp_path / "b.parquet", batch=2)
    assert len(built) == 2


def test_progress_logs_the_rate_and_the_time_left(paper, tmp_path, caplog) -> None:
    caplog.set_level("INFO", logger="colift.study.run")
    run_sweep(prepare(paper, [parse_vary("object.mass=15,20,25")], ["none"]), tmp_path / "p.pq")
    lines = [r.getMessage() for r in caplog.records if r.name == "colift.study.run"]
    assert lines, "no progress logged"
    last = lines[-1]
    assert re.fullmatch(r"sweep: \[#{20}\] 3/3 points, [0-9.e+]+ points/s, 0 s left", last), last


def test_cli_sweep_on_a_running_cluster(paper, cluster_address, tmp_path, capsys) -> None:
    out = tmp_path / "sched.parquet"
    argv = ["sweep", "paper", "--grid", str(GRID), "--vary", "object.mass=15,20"]
    assert main([*argv, "--scheduler", cluster_address, "--out", str(out)]) == 0
    assert f"on the cluster at {cluster_address}" in capsys.readouterr().out
    rows = _rows(out)
    assert rows[1]["traversal_time"] == colift.plan(paper, "none").traversal_time
    assert main([*argv, "--scheduler", cluster_address, "--workers", "2", "--out", str(out)]) == 2
    assert "a --scheduler's cluster has its own workers" in capsys.readouterr().err


def test_a_layout_search_on_the_cluster_equals_the_serial_one(paper, cluster_address) -> None:
    from colift.study.layout import search_layout

    free = [parse_vary("robots.left.grasp.0=-1.0:-0.2")]
    serial = search_layout(paper, free, "none", samples=4, starts=2, max_plans=8)
    dask = search_layout(
        paper, free, "none", samples=4, starts=2, max_plans=8, scheduler=cluster_address
    )
    assert (dask.values, dask.traversal_time) == (serial.values, serial.traversal_time)
    assert (dask.sampled, dask.local_plans) == (serial.sampled, serial.local_plans)


def test_sigterm_stops_a_sweep_as_ctrl_c_does() -> None:
    import signal
    import time

    from colift.cli._args import interrupted_by_term

    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(KeyboardInterrupt), interrupted_by_term():
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises long before
    assert signal.getsignal(signal.SIGTERM) is before


def test_cli_interrupted_sweep_keeps_its_rows(paper, tmp_path, capsys, monkeypatch) -> None:
    real, calls = study_run.plan_batch, []

    def interrupted(spec, batch):
        calls.append(batch)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(spec, batch)

    monkeypatch.setattr(study_run, "plan_batch", interrupted)
    out = tmp_path / "cut.parquet"
    argv = ["sweep", "paper", "--grid", str(GRID), "--vary", "object.mass=15,20,25"]
    assert main([*argv, "--workers", "0", "--batch", "1", "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "holds the rows so far; add --resume" in err and "colift: interrupted" in err
    assert [r["object.mass"] for r in _rows(out)] == [15.0]
    monkeypatch.setattr(study_run, "plan_batch", real)
    assert main([*argv, "--workers", "0", "--resume", "--out", str(out)]) == 0
    assert "resumed: 1 points already in" in capsys.readouterr().out
    assert [r["object.mass"] for r in _rows(out)] == [15.0, 20.0, 25.0]


def test_the_rate_counts_from_the_first_result(monkeypatch, caplog) -> None:
    """10 s of start-up, then 10 points in 10 s: 1 point/s, and 20 points left take 20 s."""
    import threading

    clock = iter([0.0, 10.0, 20.0])
    real, me = study_run.time.monotonic, threading.get_ident()
    # the fake clock is this thread's only: a thread left from an earlier test (Dask's
    # event loop) reading the clock took a value once and the test failed on its own
    monkeypatch.setattr(
        study_run.time,
        "monotonic",
        lambda: next(clock) if threading.get_ident() == me else real(),
    )
    caplog.set_level("INFO", logger="colift.study.run")
    progress = study_run._Progress(31)  # t = 0
    progress.add(1)  # t = 10: the first result (start-up over)
    progress.add(10)  # t = 20
    last = caplog.records[-1].getMessage()
    assert last == "sweep: [#######-------------] 11/31 points, 1 points/s, 20 s left"


def test_a_urdf_robots_base_by_its_path(tmp_path) -> None:
    """``robots.right.base.xyz.0`` of ``ur5-pair`` against the same edit made in the
    scenario's TOML text by hand."""
    import tomllib

    from colift.scenario import scenario_from_dict, scenario_to_toml

    sc = load_scenario("ur5-pair").with_grid(21)
    out = tmp_path / "ur5.parquet"
    run_sweep(prepare(sc, [parse_vary("robots.right.base.xyz.0=0.2")], ["none"]), out)
    [row] = _rows(out)
    text = scenario_to_toml(sc)
    given = "base = { xyz = [0.18, 0.66, 0.0]"
    assert text.count(given) == 1
    edited = scenario_from_dict(tomllib.loads(text.replace(given, given.replace("0.18", "0.2"))))
    want = colift.plan(edited, "none")
    assert row["status"] == want.status and row["traversal_time"] == want.traversal_time


def test_resume_refuses_a_file_of_another_scenario(paper, tmp_path) -> None:
    out = tmp_path / "a.parquet"
    axes = [parse_vary("object.mass=15")]
    run_sweep(prepare(paper, axes, ["none"]), out)
    other = paper.with_limits(internal_force=100.0)  # same name, same fields
    with pytest.raises(colift.ColiftError, match="was planned on another scenario than 'paper'"):
        run_sweep(prepare(other, axes, ["none"]), out, resume=True)


def test_a_parquet_file_of_no_sweep_is_refused(tmp_path) -> None:
    import pyarrow as pa

    from colift.study.table import read_table

    plain = tmp_path / "plain.parquet"
    pq.write_table(pa.table({"x": [1.0]}), plain)
    with pytest.raises(colift.ColiftError, match="is not a colift sweep file"):
        read_table(plain)


_SPEC_TEXT = st.text(alphabet="0123456789.:,-+einfa ", max_size=14)


@given(
    field=st.sampled_from(["object.mass", "grid.points", "robots.right.base.0", "limits.x"]),
    spec=_SPEC_TEXT,
    samples=st.one_of(st.none(), st.integers(-2, 40)),
)
@example(field="object.mass", spec="10:20:3", samples=None)
@example(field="object.mass", spec="1:2", samples=8)
@example(field="grid.points", spec="3:11:5", samples=None)
@example(field="grid.points", spec="3:4", samples=5)
@example(field="object.mass", spec="-1:5:3", samples=None)
@example(field="robots.right.base.0", spec="1e400:2:3", samples=None)
@example(field="object.mass", spec="nan,1", samples=None)
@example(field="object.mass", spec="1:2:99999999999999999999", samples=None)
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_any_spec_is_points_or_one_clean_error(paper, field, spec, samples) -> None:
    """No SPEC text makes anything but points or a ColiftError of one line."""
    try:
        prep = prepare(paper, [parse_vary(f"{field}={spec}")], ["none"], samples)
    except colift.ColiftError as exc:
        assert len(str(exc).splitlines()) == 1 and str(exc)
        return
    assert prep.points.ndim == 2 and prep.points.shape[1] == 1 and len(prep.points) >= 1
    assert np.all(np.isfinite(prep.points))


def test_a_grid_over_the_memory_budget_is_refused_up_front(paper, monkeypatch) -> None:
    monkeypatch.setenv("COLIFT_MEMORY_BUDGET", "1G")  # fits 61 points, not 150,000
    with pytest.raises(ScenarioError, match="grid.points: 150000 points: planning 'paper'"):
        prepare(paper, [parse_vary("grid.points=61,150000")], ["optimal"])
