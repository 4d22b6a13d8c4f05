"""Joint velocity and acceleration limits (issue 10 §2): rows, MVCs, every strategy,
the continuous-time check, the summary, bad input.

Oracle: toppra 0.6.10 with its own ``JointVelocityConstraint`` and
``JointAccelerationConstraint`` added to the same torque rows.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import variant
from oracles import toppra_time_with_rates

from colift import ColiftError, load_scenario, plan, scenario_from_dict
from colift.cli import main, summary
from colift.problem.boxes import rate_box, torque_box
from colift.problem.problem import build_problem
from colift.scenario import scenario_to_toml
from colift.topp.rows import fix_eta

VEL = (3.0, 3.0, 3.0)
ACC = (20.0, 20.0, 20.0)


def limited(sc, vel=VEL, acc=ACC, robots=None):
    rob = tuple(
        dataclasses.replace(r, velocity_limits=vel, acceleration_limits=acc)
        if robots is None or i in robots
        else r
        for i, r in enumerate(sc.robots)
    )
    return dataclasses.replace(sc, robots=rob)


@pytest.fixture(scope="module")
def paper_rates():
    return limited(load_scenario("paper").with_grid(301))


@pytest.mark.parametrize(
    "vel, acc",
    [(VEL, None), (None, ACC), (VEL, ACC), ((math.inf, 2.0, math.inf), (math.inf, 15.0, 8.0))],
)
def test_none_matches_toppra_with_its_joint_constraints(vel, acc):
    sc = limited(load_scenario("paper").with_grid(301), vel, acc)
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb, check=False)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    inf3 = (math.inf,) * 3
    T = toppra_time_with_rates(
        fix_eta(torque_box(pb), None),  # torque rows only: toppra adds the rate rows
        pb.s,
        dq,
        ddq,
        np.array((vel or inf3) * 2),
        np.array((acc or inf3) * 2),
    )
    assert T is not None
    assert res.traversal_time == pytest.approx(T, rel=1e-3)
    # and the limits change the plan (the rows are not vacuous)
    assert (
        res.traversal_time
        > 1.05 * plan(load_scenario("paper").with_grid(301), "none", check=False).traversal_time
    )


def test_plans_respect_velocity_and_acceleration_everywhere(paper_rates):
    for strategy in ("none", "optimal", "fuzzy"):
        res = plan(paper_rates, strategy)
        assert res.status == "ok", (strategy, res.message)
        # independent of the rows: q̇ and q̈ from q′, q″ and the profile at the nodes
        pb = build_problem(paper_rates, res.s)
        u = np.append(res.sddot, res.sddot_end)
        for i, jp in enumerate(pb.joints):
            qd = jp.dq * res.sdot[:, None]
            qdd = jp.dq * u[:, None] + jp.ddq * (res.sdot**2)[:, None]
            assert np.all(np.abs(qd).max(axis=0) <= np.array(VEL) * (1 + 1e-6))
            assert np.all(np.abs(qdd[:-1]).max(axis=0) <= np.array(ACC) * (1 + 1e-6))
            np.testing.assert_allclose(res.qd[i], qd, rtol=0, atol=1e-12)
        # between grid points too (the continuous-time check sees the rate rows)
        assert res.continuous_check.max_ratio <= 1 + paper_rates.planner.tolerance


def test_binding_velocity_is_named_in_the_summary_and_json(paper_rates, tmp_path, capsys):
    res = plan(paper_rates, "none")
    vuse = res.rate_use()[0].max(axis=1)  # (n, 3)
    binding = [
        f"{r.name}.joint{j + 1} (velocity)"
        for i, r in enumerate(paper_rates.robots)
        for j in range(3)
        if vuse[i, j] >= 1 - 1e-6
    ]
    assert binding  # 3 rad/s binds on this path
    assert set(binding) <= set(res.binding_joints())
    assert all(b in summary(res) for b in binding)


def test_velocity_rows_bound_the_mvc(paper_rates):
    """With velocity limits alone the MVC is at most min_j v_j/|q′_j| (hand formula)."""
    sc = limited(load_scenario("paper").with_grid(101), VEL, None)
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb, check=False)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    with np.errstate(divide="ignore"):
        bound = np.min(np.array(VEL * 2)[None, :] / np.abs(dq), axis=1)
    assert np.all(res.mvc_common <= bound * (1 + 1e-9))
    # each robot's own MVC obeys its own joints' bound
    for i, name in enumerate(pb.index.names):
        own = np.min(np.array(VEL)[None, :] / np.abs(pb.joints[i].dq), axis=1)
        assert np.all(res.mvc_robots[name] <= own * (1 + 1e-9))


def test_rate_box_rows_are_the_stated_formulas(paper_rates):
    pb = build_problem(paper_rates.with_grid(11))
    box = rate_box(pb)
    assert box is not None and np.all(box.D == 0)
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    u, x = np.full(pb.N, 0.7), np.full(pb.N, 2.3)
    y = box.value(u, x, None)
    vel = [j for j, lab in enumerate(box.labels) if lab.endswith(".velocity")]
    acc = [j for j, lab in enumerate(box.labels) if lab.endswith(".acceleration")]
    np.testing.assert_allclose(y[:, vel], dq**2 * 2.3)  # q′² ṡ², against v²
    np.testing.assert_allclose(box.rad0[:, vel], 9.0)
    np.testing.assert_allclose(y[:, acc], dq * 0.7 + ddq * 2.3)
    np.testing.assert_allclose(box.rad0[:, acc], 20.0)


def test_unlimited_robot_has_no_rows():
    sc = limited(load_scenario("paper").with_grid(21), (math.inf,) * 3, None)
    assert all(r.velocity_limits is None for r in sc.robots)
    assert rate_box(build_problem(sc)) is None


def test_lp_and_elimination_agree_with_rates(paper_rates):
    sc = paper_rates.with_grid(201).with_planner(discretization="collocation")
    pb = build_problem(sc)
    T = [
        plan(sc.with_planner(optimal_method=m), "optimal", problem=pb, check=False).traversal_time
        for m in ("eliminate", "lp")
    ]
    assert T[1] == pytest.approx(T[0], rel=1e-6)


@pytest.mark.parametrize(
    "field, value, needle",
    [
        ("velocity_limits", [3.0, -1.0, 3.0], "robots[0].velocity_limits[1]"),
        ("velocity_limits", [3.0, 0.0, 3.0], "robots[0].velocity_limits[1]"),
        ("velocity_limits", [3.0, 3.0], "robots[0].velocity_limits"),
        ("acceleration_limits", [3.0, float("nan"), 3.0], "robots[0].acceleration_limits[1]"),
        ("acceleration_limits", "fast", "robots[0].acceleration_limits"),
    ],
)
def test_bad_rate_limits_name_robot_and_field(tmp_path, capsys, field, value, needle):
    d = variant()
    d["robots"][0][field] = value
    with pytest.raises(ColiftError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        scenario_from_dict(d)
    # and through the CLI: one line, exit 2, no output file
    good = variant()
    text = scenario_to_toml(scenario_from_dict(good))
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


def test_rate_limits_round_trip_through_toml(paper_rates):
    text = scenario_to_toml(paper_rates)
    assert "velocity_limits = [3.0, 3.0, 3.0]" in text
    import tempfile
    from pathlib import Path

    from colift.scenario import load_scenario as load

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "r.toml"
        p.write_text(text)
        back = load(str(p))
    assert back.robots == paper_rates.robots


@pytest.mark.parametrize("name", ["ur5-pair", "paper"])
def test_each_robots_mvc_is_the_lp_optimum_of_its_own_rows(name):
    """robot_mvcs (eq. 24) against scipy's LP, point by point: the largest ``ṡ²`` for
    which some ``s̈`` satisfies robot i's own rows, written here from the problem's
    coefficients (``|a u + b x + c + d η| ≤ τ`` on its joints, ``q′_j² x ≤ v_j²`` on its
    velocity-limited joints), under a random internal wrench. (Another robot's columns,
    a lost velocity row or a padding row that binds gives other curves.)"""
    from scipy.optimize import linprog

    from colift.problem.mvc import robot_mvcs

    sc = load_scenario(name).with_grid(41)
    pb = build_problem(sc)
    assert not pb.has_friction
    eta = np.random.default_rng(8).normal(scale=2.0, size=(pb.N, pb.d.shape[-1]))
    cap = 50.0
    got = robot_mvcs(pb, eta, cap)
    robots = list(zip(sc.robots, pb.index.dofs, strict=True))
    vel = np.concatenate([r.velocity_limits or (np.inf,) * n for r, n in robots])
    acc = np.concatenate([r.acceleration_limits or (np.inf,) * n for r, n in robots])
    dq = np.concatenate([jp.dq for jp in pb.joints], axis=1)
    ddq = np.concatenate([jp.ddq for jp in pb.joints], axis=1)
    c_eta = pb.c + np.einsum("njk,nk->nj", pb.d, eta)
    for i in range(pb.index.n):
        cols = np.arange(pb.index.nq)[pb.index.joints(i)]
        for k in range(pb.N):
            a, b, c, tau = pb.a[k, cols], pb.b[k, cols], c_eta[k, cols], pb.limits[cols]
            A = np.concatenate([np.stack([a, b], 1), -np.stack([a, b], 1)])
            ub = np.concatenate([tau - c, tau + c])
            v, al, d1, d2 = vel[cols], acc[cols], dq[k, cols], ddq[k, cols]
            fv, fa = np.isfinite(v), np.isfinite(al)
            A = np.concatenate(
                [A, np.stack([0 * v[fv], d1[fv] ** 2], 1), np.stack([d1, d2], 1)[fa]]
            )
            A = np.concatenate([A, -np.stack([d1, d2], 1)[fa]])
            ub = np.concatenate([ub, v[fv] ** 2, al[fa], al[fa]])
            lp = linprog([0.0, -1.0], A_ub=A, b_ub=ub, bounds=[(None, None), (0, cap * cap)])
            ref = np.sqrt(lp.x[1]) if lp.status == 0 else 0.0
            assert got[i, k] == pytest.approx(ref, rel=1e-7, abs=1e-9), (i, k)
    if name == "ur5-pair":  # its velocity rows bind: without them the curves differ
        assert not np.allclose(robot_mvcs(pb, eta, cap, rates=None), got)
