"""Each ``[limits]`` field set alone is enforced by `optimal` and reported truthfully.

Only ``internal_force`` alone, and all four together, were tested; a limit row mapped
to the wrong field (``internal_moment`` bounding nothing, or the check reading the
force components) went unnoticed. For each field alone, on `paper` at 61 points:

- the peak is recomputed by the test from the plan's wrenches (``|n|`` of the
  internal wrench for ``internal_moment``, and so on), and must sit at the limit
  (the unlimited optimum exceeds it);
- every field's check reports that peak, and only the set one is enforced;
- the time equals an independent convex solve (Verscheure et al. 2009, cvxpy +
  Clarabel, ``tests/oracles.py``) whose limit rows the test builds itself, from
  numpy's ``pinv(W)`` and the hand-derived ``F₀`` of the straight path.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import verscheure_time

from colift import load_scenario, plan
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.topp.rows import BoxRows

#: (field, value): each below the unlimited optimum's peak on `paper` (378.8 N,
#: 181.7 N·m, 444.2 N, 182.1 N·m at 61 points)
CASES = [
    ("internal_moment", 20.0),
    ("internal_force", 50.0),
    ("grasp_moment", 40.0),
    ("grasp_force", 200.0),
]


def _peaks(res):
    """Each field's peak from the plan's wrenches (n, N, 3), computed here."""
    Fi, F = res.internal, res.wrenches
    return {
        "internal_force": float(np.abs(Fi[:, :, :2]).max()),
        "internal_moment": float(np.abs(Fi[:, :, 2]).max()),
        "grasp_force": float(np.abs(F[:, :, :2]).max()),
        "grasp_moment": float(np.abs(F[:, :, 2]).max()),
    }


def _own_limit_rows(pb, field, value):
    """``|component| ≤ value`` for each robot, as box rows in (s̈, ṡ², η)."""
    sc = pb.scenario
    N = pb.N
    comps = (0, 1) if field.endswith("force") else (2,)
    d = np.asarray(sc.path.waypoints[1]) - np.asarray(sc.path.waypoints[0])
    A0 = np.tile([sc.mass * d[0], sc.mass * d[1], sc.inertia * d[2]], (N, 1))  # F₀ per s̈
    C0 = np.tile([0.0, sc.mass * sc.gravity, 0.0], (N, 1))
    Wp = np.linalg.pinv(pb.grasp.W)  # (N, 6, 3), numpy's SVD pseudo-inverse
    A, C, D = [], [], []
    for i in range(2):
        for c in comps:
            j = 3 * i + c
            if field.startswith("grasp"):
                A.append(np.einsum("nk,nk->n", Wp[:, j], A0))
                C.append(np.einsum("nk,nk->n", Wp[:, j], C0))
            else:
                A.append(np.zeros(N))
                C.append(np.zeros(N))
            D.append(pb.grasp.B[:, j, :])
    m = len(A)
    z = np.zeros((N, m))
    return BoxRows(
        A=np.column_stack(A),
        Bx=z.copy(),  # the straight path: X″ = 0, so F₀ has no ṡ² term
        C=np.column_stack(C),
        D=np.stack(D, axis=1),
        mid0=z.copy(),
        mid1=z.copy(),
        rad0=z + value,
        rad1=z.copy(),
        labels=tuple(f"own.{field}.{k}" for k in range(m)),
    )


@pytest.fixture(scope="module")
def base():
    sc = load_scenario("paper").with_grid(61)
    pb = build_problem(sc)
    return sc, pb, plan(sc, "optimal", problem=pb, check=False)  # the convex solve's grid


@pytest.mark.parametrize("field, value", CASES)
def test_limit_alone_is_enforced_and_reported(base, field, value):
    sc, pb, free = base
    assert _peaks(free)[field] > 1.5 * value  # the limit has something to cut
    lim_sc = sc.with_limits(**{field: value})
    # the collocation plan on the convex solve's uniform grid (no refinement)
    res = plan(lim_sc, "optimal", problem=build_problem(lim_sc), check=False)
    assert res.status == "ok"
    own = _peaks(res)
    assert own[field] <= value * (1 + 1e-6) + 1e-9
    assert own[field] >= value * (1 - 1e-3)  # it binds: the optimum presses against it
    for name, chk in res.limit_checks.items():
        assert chk["peak"] == pytest.approx(own[name], rel=1e-12, abs=1e-12), name
        if name == field:
            assert chk["enforced"] and chk["satisfied"] and chk["limit"] == value
        else:
            assert not chk["enforced"] and chk["limit"] is None and chk["satisfied"]
    assert res.traversal_time > free.traversal_time * (1 + 1e-3)
    assert res.torque_use().max() <= 1 + 1e-6
    # the time is the convex optimum with the test's own limit rows
    box = BoxRows.stack(torque_box(pb), _own_limit_rows(pb, field, value))
    T = verscheure_time(box, pb.s, interpolation=True)  # the default scheme of optimal
    assert T == pytest.approx(res.traversal_time, rel=5e-3)


def test_none_only_checks_a_limit_set_alone(base):
    """`none` does not enforce it (its internal wrench is zero) but still reports it."""
    sc, _, _ = base
    lim_sc = sc.with_limits(grasp_moment=40.0)
    res = plan(lim_sc, "none")
    own = _peaks(res)
    chk = res.limit_checks["grasp_moment"]
    assert not chk["enforced"] and chk["peak"] == pytest.approx(own["grasp_moment"])
    assert chk["satisfied"] is (own["grasp_moment"] <= 40.0 * (1 + 1e-6) + 1e-9)
    assert own["internal_moment"] == 0.0


def test_fuzzy_with_a_limit_it_does_not_enforce_plans_and_reports_it():
    """fuzzy only reports [limits]: a violated internal_force must neither drive the
    refinement (tightening torques cannot fix it) nor, through a tightened problem,
    end in a false "cannot hold the panel at rest" error (it did: exit 2)."""
    from colift import load_scenario

    sc = load_scenario("paper").with_grid(201).with_limits(internal_force=50.0)
    res = plan(sc, "fuzzy")
    assert res.status == "ok"
    chk = res.limit_checks["internal_force"]
    assert not chk["enforced"] and not chk["satisfied"] and chk["peak"] > 50.0
    assert "internal" not in res.continuous_check.joint
    # a refined fuzzy plan (tightened torque rows) plans its none reference too
    curve = plan(load_scenario("curve").with_grid(5), "fuzzy")
    assert curve.status in ("ok", "limits_exceeded") and curve.continuous_check.refinements >= 1


def test_refinement_tightens_the_limits_rows_too():
    """`paper` at 61 points with ``grasp_force = 200`` N and ``internal_force = 120`` N:
    the plan exceeds the internal-force limit between grid points at first (measured:
    left fx, 2.6 % over when the tightening leaves the ``[limits]`` rows alone), and the
    refinement by tightening must bring it within tolerance like a torque row."""
    import dataclasses

    from colift.scenario import Limits

    sc = load_scenario("paper").with_grid(61)
    sc = dataclasses.replace(sc, limits=Limits(grasp_force=200.0, internal_force=120.0))
    res = plan(sc, "optimal")
    assert res.status == "ok", res.message
    chk = res.continuous_check
    assert chk.passed and chk.refinements >= 1
    F = np.abs(res.internal[:, :, :2]).max()
    assert F <= 120.0 * (1 + sc.planner.tolerance)


def test_steps_are_found_both_ways_by_hand():
    """A torque rising by 60 N·m then falling by 70 N·m between grid points (limit 100,
    threshold 50 %): two steps, the fall as large as it is; 40 N·m is none."""
    from colift.planning.diagnostics import find_steps

    s = np.linspace(0.0, 1.0, 5)
    tau = np.array([0.0, 60.0, -10.0, 30.0, 30.0])[None, :, None]
    steps = find_steps(s, ["left"], tau, np.array([[100.0]]), np.zeros((1, 5, 3)),
                       (1e3, "f"), (1e3, "m"))
    assert [(st.i, st.jump) for st in steps] == [(0, 60.0), (1, 70.0)]


def test_a_limit_is_satisfied_within_round_off_only():
    """The ``[limits]`` report: an internal force 0.5 % over its 100 N limit is not
    satisfied, one 1e-5 N (1e-7 relative) over is (the plan's own round-off)."""
    import dataclasses

    from colift.planning.diagnostics import limit_checks
    from colift.scenario import Limits

    sc = load_scenario("paper").with_grid(5)
    sc = dataclasses.replace(sc, limits=Limits(internal_force=100.0))
    pb = build_problem(sc)
    for peak, ok in ((100.5, False), (100.0 + 1e-5, True)):
        F_int = np.zeros((pb.N, 6))
        F_int[2, 0] = peak
        got = limit_checks(pb, np.zeros((pb.N, 6)), F_int, True)["internal_force"]
        assert got["peak"] == peak and got["satisfied"] is ok
