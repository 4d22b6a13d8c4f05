"""The fuzzy strategy's own output: ζ after one iteration of §4.4 against the engine.

The engine is checked against scikit-fuzzy (``test_fuzzy_engine.py``), but nothing
pinned what the strategy feeds it. Here one iteration (``max_iter = 1``) is rebuilt by
the test from the problem alone:

- each robot's MVC with ``ζ = 0`` by an LP per point (scipy HiGHS: max ``ṡ²`` over
  ``s̈`` subject to that robot's three torque rows), ``e = ṡ₁max − ṡ₂max``;
- ``e_scale`` = the mean common MVC with ``ζ = 0`` (the same LP over all six rows);
- ``de/ds`` by the test's own finite differences on the grid spacing ``Δ``;
- ``P1y − P2y`` from the path and the grasp offsets, over ``|p1 − p2|``;
- then step 9–11 by calling :func:`colift.fuzzy.infer` directly:
  ``ζ = (FIS_static(e, ΔPy) + clip(FIS_velocity(de/ds, e), ±1)) · m g``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import linprog

from colift import load_scenario, plan
from colift.problem.problem import build_problem
from colift.strategies.fuzzy import FuzzyStrategy
from colift.strategies.fuzzy_engine import infer
from colift.strategies.fuzzy_rules import TABLES


def _lp_mvc(a, b, c, U, cap):
    """max x over (u, x) with |a u + b x + c| ≤ U (one point, some joints), by HiGHS."""
    M = np.column_stack([a, b])
    res = linprog(
        [0.0, -1.0],
        A_ub=np.vstack([M, -M]),
        b_ub=np.concatenate([U - c, U + c]),
        bounds=[(None, None), (0.0, cap * cap)],
        method="highs",
    )
    assert res.status == 0, res.message
    return float(np.sqrt(res.x[1]))


def _own_fd(e, delta):
    """de/ds: central differences inside, one-sided at the two ends."""
    out = np.empty_like(e)
    out[1:-1] = (e[2:] - e[:-2]) / (2 * delta)
    out[0] = (e[1] - e[0]) / delta
    out[-1] = (e[-1] - e[-2]) / delta
    return out


def _one_iteration_by_hand(pb):
    sc = pb.scenario
    cap = sc.planner.mvc_cap
    N = pb.N
    mvc = np.array(
        [
            [_lp_mvc(pb.a[k, j], pb.b[k, j], pb.c[k, j], pb.limits[j], cap) for k in range(N)]
            for j in pb.index.joint_slices  # joint arrays are flat (N, nq) (issue 10)
        ]
    )
    common = np.array(
        [
            _lp_mvc(pb.a[k].ravel(), pb.b[k].ravel(), pb.c[k].ravel(), pb.limits.ravel(), cap)
            for k in range(N)
        ]
    )
    e = mvc[0] - mvc[1]
    e_scale = common.mean()
    delta = 1.0 / (N - 1)
    s = np.linspace(0.0, 1.0, N)
    a, b = np.asarray(sc.path.waypoints)
    X = a + s[:, None] * (b - a)  # the straight path
    (p1x, p1y), (p2x, p2y) = sc.robots[0].grasp, sc.robots[1].grasp
    th = X[:, 2]
    P1y = X[:, 1] + np.sin(th) * p1x + np.cos(th) * p1y
    P2y = X[:, 1] + np.sin(th) * p2x + np.cos(th) * p2y
    dp = (P1y - P2y) / np.hypot(p1x - p2x, p1y - p2y)
    en = e / e_scale
    den = _own_fd(e, delta) / e_scale
    mg = sc.mass * sc.gravity
    zeta = np.zeros((N, 6))
    for el, col in ((1, 0), (7, 3)):
        static, velocity = TABLES[el]
        z_s = infer(static, en, dp)
        dz = np.clip(infer(velocity, den, en), -1.0, 1.0)
        zeta[:, col] = (z_s + dz) * mg
    return zeta, e, e_scale, den


@pytest.fixture(scope="module", params=[101, 201])
def one_iteration(request):
    sc = load_scenario("paper").with_grid(request.param)
    pb = build_problem(sc)
    strat = FuzzyStrategy(dataclasses.replace(sc.fuzzy, max_iter=1))
    res = plan(sc, strat, problem=pb, check=False)  # the uniform grid the test derives on
    return pb, res, _one_iteration_by_hand(pb)


def test_inputs_are_what_the_test_derives(one_iteration):
    pb, res, (_, e, e_scale, den) = one_iteration
    x = res.extras
    assert x["params"]["e_scale_used"] == pytest.approx(e_scale, rel=1e-9)
    assert np.allclose(x["e_before"], e, rtol=0, atol=1e-8)
    # the case is not trivial: |de/ds| / e_scale spans the unsaturated range
    assert 0.05 < np.median(np.abs(den)) < 1.0


def test_zeta_after_one_iteration_is_the_engine_on_own_inputs(one_iteration):
    pb, res, (zeta_hand, e, e_scale, _) = one_iteration
    x = res.extras
    zeta = np.asarray(x["zeta"])
    assert np.all(np.abs(e) > x["params"]["tol"] * e_scale)  # every point iterates once
    assert np.all(np.asarray(x["iterations"]) == 1)
    lam = np.asarray(x["hold_scale"])
    assert not np.any(x["hold_projected"])
    full = lam == 1.0
    assert full.mean() > 0.8  # most points keep the rule output unscaled
    mg = pb.scenario.mass * pb.scenario.gravity
    assert np.allclose(zeta[full], zeta_hand[full], rtol=0, atol=1e-7 * mg)
    # where the holdability limiter acted, ζ is the rule output scaled by λ ∈ [0, 1)
    assert np.allclose(zeta[~full], lam[~full, None] * zeta_hand[~full], rtol=0, atol=1e-7 * mg)
    assert np.all((lam >= 0) & (lam <= 1))
    assert np.all(zeta[:, [1, 2, 4, 5]] == 0.0)
    # and the plan's internal wrench is (I − W⁺W) ζ of that ζ
    P = pb.grasp.P
    Fint = np.einsum("nij,nj->ni", P, zeta)
    assert np.allclose(res.internal.transpose(1, 0, 2).reshape(pb.N, -1), Fint, rtol=0, atol=1e-9)
