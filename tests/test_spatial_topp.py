"""End to end on ur5-demo: spatial torque coefficients and the URDF's velocity limits as
colift's one-sided rows, through the existing TOPP-RA, against the reference's T_none,
MVC means and peak torque use (strategy none: F = W⁺F₀, η = 0). The rows are the
planner's own (``torque_box``, ``rate_box`` of ``build_problem``), the plan is ``plan``'s
on the reference's grid (``check=False``: the reference has no continuous-time check)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_spatial_reference import REF, TOML

from colift import build_problem, load_scenario, plan
from colift.problem.boxes import rate_box, rate_limits, torque_box
from colift.topp.interval import x_interval
from colift.topp.profile import traversal_times
from colift.topp.reachability import reachability
from colift.topp.rows import Rows, fix_eta


@pytest.fixture(scope="module")
def rows():
    sc = load_scenario(TOML)
    pb = build_problem(sc)
    torque = fix_eta(torque_box(pb), None)  # |τ| ≤ U with η = 0
    vel, acc = rate_limits(pb)  # the URDF's velocity limits, no acceleration limits
    assert np.all(np.isfinite(vel)) and not np.isfinite(acc).any()
    velocity = fix_eta(rate_box(pb), None)  # |q′_j| ṡ ≤ v_j  ⇔  q′_j² x ≤ v_j²
    res = plan(sc, "none", problem=pb, check=False)
    return pb, torque, velocity, res, json.loads(REF.read_text())


def test_mvc_means(rows):
    _, torque, velocity, res, ref = rows
    for r, key in (
        (torque, "mean_common_mvc_none_torque_rows_only"),
        (Rows.stack(torque, velocity), "mean_common_mvc_none"),
    ):
        _, xmax = x_interval(r)
        assert np.sqrt(xmax).mean() == pytest.approx(ref[key], abs=1e-4)
    # the plan's common MVC is the same curve (nothing capped)
    assert not res.mvc_capped.any()
    assert res.mvc_common.mean() == pytest.approx(ref["mean_common_mvc_none"], abs=1e-4)
    _, xv = x_interval(velocity)
    _, xc = x_interval(Rows.stack(torque, velocity))
    assert np.sum(np.isclose(xv, xc, rtol=1e-9)) == ref["velocity_bound_points_of_the_mvc"]


def test_traversal_time_and_peak_torque_use(rows):
    pb, torque, velocity, res, ref = rows
    prof = reachability(Rows.stack(torque, velocity), pb.s)
    assert prof.status == "ok"
    T = traversal_times(pb.s, prof.x)[-1]
    assert T == pytest.approx(ref["T_none"], rel=1e-4)
    assert res.ok, res.message
    assert res.traversal_time == pytest.approx(ref["T_none"], rel=1e-4)
    N = len(pb.s)
    a, b, c = (x[:-1] for x in (pb.a, pb.b, pb.c))  # stages 0 … N−2, flat over joints
    tau = a * prof.u[:, None] + b * prof.x[:-1, None] + c
    use = (np.abs(tau).max(axis=0) / pb.limits).reshape(2, 6)
    plan_use = res.torque_use()[:, : N - 1].max(axis=1)  # the plan's, over the same stages
    for i, name in enumerate(("left", "right")):
        want = ref["peak_torque_use_none_per_joint"][name]
        assert np.allclose(use[i], want, rtol=0, atol=2e-6)
        assert np.allclose(plan_use[i], want, rtol=0, atol=2e-6)
