"""Issue 10: any number of robots, and a core that spatial arms slot into.

Expected values come from derivations in the test (hand-built W, Newton–Euler by
hand, finite differences of the inverse kinematics) or from independent solvers
(toppra, cvxpy via :mod:`oracles`), never from colift's own intermediate arrays.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from oracles import mvc_lp, panel_wrench_line, toppra_time, verscheure_time

from colift import ScenarioError, StrategyError, load_scenario, plan, scenario_from_dict
from colift.cli import main
from colift.core.path import sample_in_plane
from colift.layout import RobotIndex
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.results.document import read_result, result_to_dict, validate_result
from colift.robots.planar.grasp import grasp_map
from colift.robots.planar.kinematics import grasp_path, inverse_kinematics
from colift.strategies.optimal import MAX_ELIMINATED_ROWS, eliminated_row_count
from colift.topp.rows import fix_eta


@pytest.fixture(scope="module")
def trio():
    return load_scenario("trio")


@pytest.fixture(scope="module")
def trio_problem(trio):
    return build_problem(trio)


@pytest.fixture(scope="module")
def trio_none(trio, trio_problem):
    return plan(trio, "none", problem=trio_problem)


# ------------------------------------------------------------------ schema


def test_trio_is_three_robots_under_one_long_panel(trio):
    assert trio.robot_names == ("left", "middle", "right")
    gx = [r.grasp[0] for r in trio.robots]
    assert max(gx) - min(gx) == pytest.approx(2.8)  # grasps 0.1 m inside a 3 m panel
    assert trio.index.nq == 9 and trio.index.k == 6


def test_trio_is_loaded_so_that_internal_forces_matter(trio_problem):
    # holding the panel at rest with the pseudo-inverse split already takes >= 60 % of
    # some torque limit: |G + Jᵀ W⁺ C₀| / U at s̈ = ṡ = 0
    static = np.abs(trio_problem.c) / trio_problem.limits
    assert static.max() >= 0.6


def test_four_robots_from_toml_plan_with_none():
    d = _trio_dict()
    extra = dict(d["robots"][1], name="fourth", grasp=[0.7, 0.0], base=[3.0, -0.6])
    d["robots"].append(extra)
    d["grid"] = {"points": 61}
    sc = scenario_from_dict(d)
    res = plan(sc, "none", check=False)
    assert res.ok and res.torques.shape == (4, 61, 3) and res.eta.shape == (61, 9)


def _trio_dict():
    import tomllib
    from importlib import resources

    return tomllib.loads(resources.files("colift.scenarios").joinpath("trio.toml").read_text())


@pytest.mark.parametrize("count", [0, 1])
def test_fewer_than_two_robots_one_line(count, tmp_path, capsys):
    d = _trio_dict()
    d["robots"] = d["robots"][:count]
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    assert ei.value.field == "robots"
    assert str(ei.value) == f"robots: at least 2 robots are needed, got {count}"
    sc = load_scenario("trio")
    with pytest.raises(ScenarioError) as ej:
        dataclasses.replace(sc, robots=sc.robots[:count])
    assert str(ej.value) == str(ei.value)


def test_duplicate_names_among_three(trio):
    d = _trio_dict()
    d["robots"][2]["name"] = "left"
    with pytest.raises(ScenarioError, match="robot names must be unique") as ei:
        scenario_from_dict(d)
    twin = dataclasses.replace(trio.robots[2], name="left")
    with pytest.raises(ScenarioError) as ej:
        dataclasses.replace(trio, robots=(*trio.robots[:2], twin))
    assert str(ej.value) == str(ei.value)


@pytest.mark.parametrize(
    "field, value, toml_field",
    [
        ("torque_limits", (500.0, -1.0, 80.0), "robots[2].torque_limits[1]"),
        ("link_lengths", (1.6, 1.4), "robots[2].link_lengths"),
        ("elbow", 0, "robots[2].elbow"),
        ("link_masses", (7.0, float("nan"), 3.0), "robots[2].link_masses[1]"),
    ],
)
def test_scenario_built_in_code_is_validated_like_toml(trio, field, value, toml_field):
    d = _trio_dict()
    d["robots"][2][field] = list(value) if isinstance(value, tuple) else value
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    bad = dataclasses.replace(trio.robots[2], **{field: value})
    with pytest.raises(ScenarioError) as ej:
        dataclasses.replace(trio, robots=(*trio.robots[:2], bad))
    assert ei.value.field == ej.value.field == toml_field
    assert str(ej.value) == str(ei.value)


@pytest.mark.parametrize(
    "change, field",
    [
        ({"mass": -1.0}, "object.mass"),
        ({"grid_points": 2}, "grid.points"),
        ({"gravity": math.inf}, "gravity"),
        ({"name": ""}, "name"),
    ],
)
def test_top_level_fields_validated_on_replace(trio, change, field):
    with pytest.raises(ScenarioError) as ei:
        dataclasses.replace(trio, **change)
    assert ei.value.field == field


def test_with_planner_and_with_limits_validate(trio):
    with pytest.raises(ScenarioError, match="planner.tolerance"):
        trio.with_planner(tolerance=0.9)
    with pytest.raises(ScenarioError, match="planner.nonsense"):
        trio.with_planner(nonsense=1)
    with pytest.raises(ScenarioError, match="limits.internal_force"):
        trio.with_limits(internal_force=-1.0)
    with pytest.raises(ScenarioError, match="planner.refine"):
        dataclasses.replace(trio.planner, refine="yes")


# ------------------------------------------------------------------ grasp map


def _W_by_hand(theta: float, grasps: list[tuple[float, float]]) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    cols = []
    for px, py in grasps:
        rx, ry = c * px - s * py, s * px + c * py
        cols.append(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-ry, rx, 1.0]]))
    return np.hstack(cols)


def test_grasp_matrix_three_robots_by_hand(trio, trio_problem):
    # s = 0: θ = 0, grasps (−1.4, 0), (0, 0), (1.4, 0): written out in full
    W0 = np.array(
        [
            [1, 0, 0, 1, 0, 0, 1, 0, 0],
            [0, 1, 0, 0, 1, 0, 0, 1, 0],
            [0, -1.4, 1, 0, 0, 1, 0, 1.4, 1],
        ],
        dtype=float,
    )
    gm = trio_problem.grasp
    np.testing.assert_allclose(gm.W[0], W0, rtol=0, atol=1e-15)
    grasps = [r.grasp for r in trio.robots]
    for i in (trio_problem.N // 3, trio_problem.N - 1):
        theta = 0.25 * float(trio_problem.s[i])  # the path turns θ from 0 to 0.25 rad
        np.testing.assert_allclose(gm.W[i], _W_by_hand(theta, grasps), rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [2, 3, 4, 5])
def test_null_space_identities_for_n_robots(n):
    sc = load_scenario("trio")
    rng = np.random.default_rng(n)
    robots = tuple(
        dataclasses.replace(
            sc.robots[i % 3], name=f"r{i}", grasp=tuple(rng.uniform(-1.5, 1.5, 2).tolist())
        )
        for i in range(n)
    )
    ps = sample_in_plane(sc.path, np.linspace(0, 1, 7))
    gm = grasp_map(robots, ps)
    k = 3 * (n - 1)
    assert gm.B.shape == (7, 3 * n, k)
    np.testing.assert_allclose(gm.W @ gm.B, 0.0, rtol=0, atol=1e-12)
    BtB = np.swapaxes(gm.B, 1, 2) @ gm.B
    np.testing.assert_allclose(BtB, np.broadcast_to(np.eye(k), BtB.shape), rtol=0, atol=1e-12)
    assert all(np.linalg.matrix_rank(W) == 3 for W in gm.W)
    assert all(np.linalg.matrix_rank(B) == k for B in gm.B)
    np.testing.assert_allclose(
        gm.W @ gm.Wpinv, np.broadcast_to(np.eye(3), (7, 3, 3)), rtol=0, atol=1e-12
    )


def test_wrenches_sum_to_the_panel_wrench_three_robots(trio):
    """Σ f_i = m(a_c + g e_y) and Σ (n_i + r_i × f_i) = I θ̈, derived by hand for the
    straight path; with the internal forces of ``optimal`` (non-zero) as well."""
    sc = trio.with_grid(101)
    for strategy in ("none", "optimal"):
        res = plan(sc, strategy, check=False)
        assert res.ok
        u = np.append(res.sddot, res.sddot_end)
        F0 = panel_wrench_line(sc, u, res.sdot**2)
        f = res.wrenches  # (3, N, 3)
        theta = sample_in_plane(sc.path, res.s).X[:, 2]
        moment = np.zeros(res.s.shape)
        for i, rob in enumerate(sc.robots):
            px, py = rob.grasp
            rx = np.cos(theta) * px - np.sin(theta) * py
            ry = np.sin(theta) * px + np.cos(theta) * py
            moment += f[i, :, 2] + rx * f[i, :, 1] - ry * f[i, :, 0]
        scale = sc.mass * sc.gravity
        np.testing.assert_allclose(f[:, :, 0].sum(axis=0), F0[:, 0], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(f[:, :, 1].sum(axis=0), F0[:, 1], rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(moment, F0[:, 2], rtol=0, atol=1e-9 * scale)
        if strategy == "optimal":
            assert np.abs(res.internal).max() > 0.1 * scale  # the internal part is real


# ------------------------------------------------------------------ planning


def test_none_three_robots_matches_toppra(trio, trio_problem):
    res = plan(trio, "none", problem=trio_problem, check=False)
    T = toppra_time(fix_eta(torque_box(trio_problem), None), trio_problem.s)
    assert T is not None
    assert T == pytest.approx(res.traversal_time, rel=1e-3)


def test_none_three_robots_passes_the_check_and_limits(trio_none):
    assert trio_none.ok and trio_none.continuous_check.passed
    assert trio_none.torque_use().max() <= 1 + 1e-6
    assert trio_none.binding_joints()  # time-optimal: some joint is at its limit


def test_optimal_three_robots_matches_convex_solve(trio):
    """k = 6 internal-wrench coordinates: exact elimination (72 rows per point) against
    the convex time-optimal solve with η free (cvxpy + Clarabel), 61 points."""
    sc = trio.with_grid(61)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    assert res.ok and res.extras["projected_rows"] <= 72
    T = verscheure_time(torque_box(pb), pb.s, eta_free=True)
    assert T == pytest.approx(res.traversal_time, rel=5e-3)
    none = plan(sc, "none", problem=pb, check=False)
    assert res.traversal_time < 0.5 * none.traversal_time  # internal forces matter here


def test_optimal_three_robot_mvc_is_the_lp(trio_problem):
    from colift.strategies.optimal import OptimalStrategy
    from colift.topp.interval import x_interval

    box = torque_box(trio_problem)
    rows = OptimalStrategy().stage_rows(trio_problem, box)
    _, xmax = x_interval(rows, 1e4)
    for i in range(0, trio_problem.N, 40):
        assert xmax[i] == pytest.approx(mvc_lp(box, i)[0], rel=1e-6, abs=1e-9)


def test_optimal_row_bound_names_the_count_and_the_lp_solver(trio):
    sc = trio.with_grid(21).with_limits(
        internal_force=100.0, internal_moment=50.0, grasp_force=1e4, grasp_moment=1e4
    )
    pb = build_problem(sc)
    from colift.problem.boxes import limit_boxes

    count = eliminated_row_count(torque_box(pb).stack(torque_box(pb), limit_boxes(pb)))
    # 9 torque rows + 9 internal + 9 grasp rows (3 robots × fx, fy, n), k = 6
    assert count == 2 * math.comb(9 + 9 + 9, 6 + 1) and count > MAX_ELIMINATED_ROWS
    # forced elimination: refused up front, naming the count and the LP solver
    with pytest.raises(StrategyError) as ei:
        plan(sc.with_planner(optimal_method="eliminate"), "optimal", check=False)
    msg = str(ei.value)
    assert f"needs {count} rows per grid point" in msg and 'optimal_method = "lp"' in msg
    assert "\n" not in msg
    # the default (auto) picks the stage LPs here and plans
    res = plan(sc, "optimal", problem=pb, check=False)
    assert res.ok and res.extras["optimal_method"] == "lp"


def test_optimal_three_robots_with_every_limit_via_lp(trio):
    """η as LP variables instead of 1.8 M facet rows per grid point."""
    sc = (
        trio.with_grid(41)
        .with_limits(internal_force=150.0, internal_moment=80.0)
        .with_planner(optimal_method="lp")
    )
    res = plan(sc, "optimal", check=False)
    assert res.ok
    assert np.abs(res.internal[:, :, :2]).max() <= 150.0 * (1 + 1e-6)
    assert res.traversal_time < plan(sc, "none", check=False).traversal_time


def test_fuzzy_refuses_three_robots_in_one_line(trio, tmp_path, capsys):
    with pytest.raises(StrategyError, match="two-robot method") as ei:
        plan(trio.with_grid(21), "fuzzy")
    assert "3 robots" in str(ei.value) and "\n" not in str(ei.value)
    out = tmp_path / "f.json"
    code = main(["plan", "trio", "--strategy", "fuzzy", "--grid", "21", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2  # bad input, like every other ColiftError
    assert len(err.strip().splitlines()) == 1 and "two-robot method" in err
    assert not out.exists()


def test_compare_three_robots_skips_fuzzy(trio):
    from colift.planning.analysis import compare

    rows, results = compare(trio.with_grid(41))
    assert [r.strategy for r in rows] == ["none", "optimal"]
    assert rows[1].speedup > 1.5


# ------------------------------------------------------------------ payload split


def test_payload_change_reuses_the_geometry(trio, monkeypatch):
    pb = build_problem(trio.with_grid(101))
    # any recomputation of kinematics, dynamics or the grasp map would fail now
    import colift.problem.geometry as geometry_mod
    from colift.robots.planar.kind import PlanarKind

    def boom(*a, **k):
        raise AssertionError("recomputed")

    monkeypatch.setattr(geometry_mod, "path_dynamics", boom)
    for name in ("sample", "arms", "grasp_map", "grasp_action"):
        monkeypatch.setattr(PlanarKind, name, boom)
    heavy = pb.with_payload(50.0, 37.5)
    assert heavy.geometry is pb.geometry
    assert heavy.scenario.mass == 50.0 and heavy.scenario.inertia == 37.5
    monkeypatch.undo()
    fresh = build_problem(trio.with_grid(101).with_payload(50.0, 37.5))
    for f in ("a", "b", "c", "r", "d", "limits"):
        np.testing.assert_allclose(getattr(heavy, f), getattr(fresh, f), rtol=1e-13, atol=1e-12)
    r1 = plan(heavy.scenario, "none", problem=heavy, check=False)
    r2 = plan(fresh.scenario, "none", problem=fresh, check=False)
    assert r1.ok and r1.traversal_time == pytest.approx(r2.traversal_time, rel=1e-12)
    assert r1.traversal_time > plan(trio.with_grid(101), "none", check=False).traversal_time


def test_geometry_does_not_depend_on_the_payload(trio):
    g1 = build_problem(trio.with_grid(31)).geometry
    g2 = build_problem(trio.with_grid(31).with_payload(1.0, 0.1)).geometry
    for f in ("m0", "q0", "g0", "r0", "jt_wpinv", "d"):
        np.testing.assert_array_equal(getattr(g1, f), getattr(g2, f))


# ------------------------------------------------------------------ index


def test_robot_index_handles_different_joint_counts():
    ix = RobotIndex(("ur5", "panda"), (6, 7), w=6)
    assert ix.nq == 13 and ix.nw == 12 and ix.k == 6 and not ix.uniform
    assert ix.joints(1) == slice(6, 13) and ix.wrench(1) == slice(6, 12)
    assert ix.labels[6] == "panda.joint1" and len(ix.labels) == 13
    flat = np.arange(2 * 13).reshape(2, 13)
    parts = ix.split(flat)
    assert [p.shape for p in parts] == [(2, 6), (2, 7)]
    np.testing.assert_array_equal(ix.join(parts), flat)
    assert ix.force_components == (0, 1, 2) and ix.moment_components == (3, 4, 5)
    with pytest.raises(ValueError, match="unique"):
        RobotIndex(("a", "a"), (3, 3))


def test_problem_arrays_are_flat_over_the_index(trio_problem):
    ix = trio_problem.index
    assert trio_problem.a.shape == (trio_problem.N, ix.nq)
    assert trio_problem.d.shape == (trio_problem.N, ix.nq, ix.k)
    assert torque_box(trio_problem).labels == ix.labels


# ------------------------------------------------------------------ result JSON


def test_json_qd_qdd_against_finite_differences(trio, trio_none, tmp_path):
    """``qd = q′ṡ`` and ``qdd = q′s̈ + q″ṡ²`` with ``q′, q″`` by central differences of
    the closed-form inverse kinematics at ``s ± h``."""
    doc = result_to_dict(trio_none)
    assert doc["schema_version"] == 3
    path = tmp_path / "r.json"
    path.write_text(json.dumps(doc))
    doc = read_result(path)
    s = np.asarray(doc["s"])
    sd = np.asarray(doc["sdot"])
    u = np.append(np.asarray(doc["sddot"]), doc["sddot_end"])
    h = 1e-4
    for rob in trio.robots:

        def q_at(ss, rob=rob):
            X, _, _ = grasp_path(rob, sample_in_plane(trio.path, ss))
            return inverse_kinematics(rob, X, ss)

        q0, qp, qm = q_at(s), q_at(s + h), q_at(s - h)
        d1 = (qp - qm) / (2 * h)
        d2 = (qp - 2 * q0 + qm) / h**2
        qd = np.asarray(doc["qd"][rob.name])
        qdd = np.asarray(doc["qdd"][rob.name])
        assert qd.shape == qdd.shape == (s.size, 3)
        np.testing.assert_allclose(
            qd, d1 * sd[:, None], rtol=0, atol=1e-6 * max(1, np.abs(qd).max())
        )
        ref = d1 * u[:, None] + d2 * sd[:, None] ** 2
        np.testing.assert_allclose(qdd, ref, rtol=0, atol=1e-4 * max(1, np.abs(qdd).max()))
        np.testing.assert_allclose(np.asarray(doc["q"][rob.name]), q0, rtol=0, atol=1e-12)


def test_json_of_two_robots_keeps_every_key(paper):
    doc = result_to_dict(plan(paper.with_grid(51), "none", check=False))
    for key in ("q", "torques", "wrenches", "internal_wrenches", "internal_wrenches_end"):
        assert set(doc[key]) == {"left", "right"}
    assert set(doc["qd"]) == set(doc["qdd"]) == {"left", "right"}


def test_validate_result_three_robots(trio_none):
    doc = json.loads(json.dumps(result_to_dict(trio_none)))
    validate_result(doc)
    assert set(doc["torques"]) == {"left", "middle", "right"}
    bad = json.loads(json.dumps(doc))
    del bad["qd"]["middle"]
    with pytest.raises(Exception, match="result.qd: must map each robot"):
        validate_result(bad)
    bad = json.loads(json.dumps(doc))
    bad["qdd"]["right"] = bad["qdd"]["right"][:-1]
    with pytest.raises(Exception, match="result.qdd.right: expected shape"):
        validate_result(bad)
    older = json.loads(json.dumps(doc))
    del older["qd"], older["qdd"]
    validate_result(older)  # schema 2 files have neither


# ------------------------------------------------------------------ MuJoCo, figures


def test_mujoco_replay_three_robots_passes(trio_none):
    import mujoco

    from colift.output.simulate import SimSettings, simulate
    from colift.robots.planar.mjcf import build_mjcf

    sim = simulate(result_to_dict(trio_none))
    assert sim.passed, sim.checks
    m = mujoco.MjModel.from_xml_string(
        build_mjcf(trio_none.scenario, [np.zeros(3)] * 3, np.zeros(3), SimSettings())
    )
    assert m.neq == 3 and m.nu == 9 and m.nv == 12  # one weld per robot


def test_plot_and_animate_three_robots(trio_none, tmp_path):
    from PIL import Image

    from colift.output.animate import animation_gif
    from colift.output.plot import robot_color, write_figures

    doc = json.loads(json.dumps(result_to_dict(trio_none)))
    written = write_figures(doc, tmp_path)
    assert any("wrenches" in str(p) for p in written)
    assert len({robot_color(i) for i in range(8)}) == 8
    gif = tmp_path / "m.gif"
    gif.write_bytes(animation_gif(doc, fps=10))
    im = Image.open(gif).convert("RGB")
    px = np.asarray(im).reshape(-1, 3).astype(int)
    for i in range(3):  # every robot is drawn in its own colour (GIF palettes shift it a few
        c = np.array([int(robot_color(i)[k : k + 2], 16) for k in (1, 3, 5)])  # units)
        assert (np.abs(px - c).sum(axis=1) <= 12).sum() > 200, robot_color(i)


# ------------------------------------------------------------------ import structure


def _module_graph() -> dict[str, set[str]]:
    """colift's module-level imports (not those inside functions), as a graph."""
    import ast
    from pathlib import Path

    import colift

    root = Path(colift.__file__).parent
    graph: dict[str, set[str]] = {}
    for f in root.rglob("*.py"):
        rel = f.relative_to(root).with_suffix("")
        parts = ["colift", *rel.parts]
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        name = ".".join(parts)
        pkg = parts if is_pkg else parts[:-1]
        deps = set()
        for node in ast.parse(f.read_text()).body:  # top level only
            if isinstance(node, ast.ImportFrom) and node.level:
                base = pkg[: len(pkg) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
                deps.add(target)
                for alias in node.names:  # "from . import x" may name a module
                    deps.add(f"{target}.{alias.name}")
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("colift"):
                deps.add(node.module)
        graph[name] = deps
    return {k: {d for d in v if d in graph} for k, v in graph.items()}


def test_no_import_cycle_among_colift_modules():
    """No module-level import circle (plan → strategies → fuzzy → plan was one); a
    package's ``__init__`` importing its own submodules is not a circle."""
    graph = _module_graph()
    state: dict[str, int] = {}
    cycle: list[str] = []

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for d in graph[m]:
            if m.startswith(d + ".") or d == m:
                continue  # a submodule importing its parent package's names
            if state.get(d) == 1:
                cycle.extend(stack[stack.index(d) :] + [d])
                return
            if d not in state:
                visit(d, stack + [d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not cycle, " -> ".join(cycle)
    assert "colift.planning.plan" not in graph["colift.strategies.fuzzy"]


def test_strategy_modules_import_alone():
    code = "import colift.strategies.fuzzy, colift.strategies.optimal, colift.problem.mvc"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("limits", [{}, {"internal_force": 150.0}])
def test_three_robots_eliminate_and_lp_agree(trio, limits):
    """Issue 10 §3: where both stage solvers apply they give the same T (1e-6)."""
    sc = trio.with_grid(31).with_limits(**limits) if limits else trio.with_grid(31)
    pb = build_problem(sc)
    T = {
        m: plan(sc.with_planner(optimal_method=m), "optimal", problem=pb, check=False)
        for m in ("eliminate", "lp")
    }
    assert T["eliminate"].extras["optimal_method"] == "eliminate"
    assert T["lp"].extras["optimal_method"] == "lp"
    assert T["lp"].traversal_time == pytest.approx(T["eliminate"].traversal_time, rel=1e-6)
