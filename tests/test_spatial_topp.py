"""End to end on ur5-demo: spatial torque coefficients and the URDF's velocity limits as
colift's one-sided rows, through the existing TOPP-RA, against the reference's T_none,
MVC means and peak torque use (strategy none: F = W⁺F₀, η = 0)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_spatial_reference import REF, TOML

from colift.robots.spatial.assemble import build_spatial
from colift.robots.spatial.scenario import load_spatial_scenario
from colift.topp.interval import x_interval
from colift.topp.profile import traversal_times
from colift.topp.reachability import reachability
from colift.topp.rows import Rows


@pytest.fixture(scope="module")
def rows():
    pb = build_spatial(load_spatial_scenario(TOML))
    N = len(pb.s)
    a, b, c = (x.reshape(N, -1) for x in (pb.a, pb.b, pb.c))
    U = np.broadcast_to(pb.torque_limits.reshape(1, -1), a.shape)
    torque = Rows.stack(Rows(a, b, c - U), Rows(-a, -b, -c - U))
    dq2 = pb.dq.reshape(N, -1) ** 2  # |q′_j| ṡ ≤ v_j  ⇔  q′_j² x ≤ v_j²
    V = np.broadcast_to(pb.velocity_limits.reshape(1, -1) ** 2, dq2.shape)
    velocity = Rows(np.zeros_like(dq2), dq2, -V)
    return pb, torque, velocity, json.loads(REF.read_text())


def test_mvc_means(rows):
    _, torque, velocity, ref = rows
    for r, key in (
        (torque, "mean_common_mvc_none_torque_rows_only"),
        (Rows.stack(torque, velocity), "mean_common_mvc_none"),
    ):
        _, xmax = x_interval(r)
        assert np.sqrt(xmax).mean() == pytest.approx(ref[key], abs=1e-4)
    _, xv = x_interval(velocity)
    _, xc = x_interval(Rows.stack(torque, velocity))
    assert np.sum(np.isclose(xv, xc, rtol=1e-9)) == ref["velocity_bound_points_of_the_mvc"]


def test_traversal_time_and_peak_torque_use(rows):
    pb, torque, velocity, ref = rows
    prof = reachability(Rows.stack(torque, velocity), pb.s)
    assert prof.status == "ok"
    T = traversal_times(pb.s, prof.x)[-1]
    assert T == pytest.approx(ref["T_none"], rel=1e-4)
    N = len(pb.s)
    a, b, c = (x.reshape(N, -1)[:-1] for x in (pb.a, pb.b, pb.c))  # stages 0 … N−2
    tau = a * prof.u[:, None] + b * prof.x[:-1, None] + c
    use = (np.abs(tau).max(axis=0) / pb.torque_limits.reshape(-1)).reshape(2, 6)
    for i, name in enumerate(("left", "right")):
        assert np.allclose(use[i], ref["peak_torque_use_none_per_joint"][name], atol=2e-6)
