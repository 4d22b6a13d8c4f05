"""The lower end ``xmin`` of each admissible ``ṡ²`` interval, against an LP.

Where the panel can be held at rest, ``xmin = 0`` and nothing tests the Newton
iteration from the left. Here η is fixed to a fraction of the MVC-maximising internal
wrench of design.md §5 (the per-point LP of ``tests/oracles.py``, scipy HiGHS), which
leaves the panel unholdable at rest at every point: each interval is ``[xmin, xmax]``
with ``xmin > 0``. Both ends are compared with scipy HiGHS minimising and maximising
``ṡ²`` over ``(s̈, ṡ²)`` subject to the same torque rows.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import mvc_lp
from scipy.optimize import linprog

from colift import load_scenario
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.topp.interval import x_interval
from colift.topp.rows import fix_eta

CAP2 = 1e4


@pytest.fixture(scope="module")
def greedy():
    pb = build_problem(load_scenario("paper").with_grid(101))
    box = torque_box(pb)
    eta = np.array([mvc_lp(box, i)[1] for i in range(pb.N)])
    return pb, box, eta


def _lp_interval(box, eta, i):
    """(min ṡ², max ṡ²) at point i over (s̈, ṡ²) with η fixed, by HiGHS; None if empty."""
    M = np.column_stack([box.A[i], box.Bx[i]])
    c0 = box.C[i] + box.D[i] @ eta[i]
    U = box.rad0[i]
    out = []
    for sense in (1.0, -1.0):
        res = linprog(
            [0.0, sense],
            A_ub=np.vstack([M, -M]),
            b_ub=np.concatenate([U - c0, U + c0]),
            bounds=[(None, None), (0.0, CAP2)],
            method="highs",
        )
        if res.status == 2:
            return None
        assert res.status == 0, res.message
        out.append(float(res.x[1]))
    return out[0], out[1]


@pytest.mark.parametrize("scale", [0.5, 0.8])
def test_xmin_and_xmax_match_the_lp_where_rest_is_not_holdable(greedy, scale):
    pb, box, eta = greedy
    eta = scale * eta
    xmin, xmax = x_interval(fix_eta(box, eta), CAP2)
    lp = [_lp_interval(box, eta, i) for i in range(pb.N)]
    assert all(v is not None for v in lp)
    lo = np.array([v[0] for v in lp])
    hi = np.array([v[1] for v in lp])
    # the case the test is for: rest is not holdable, and the interval is not a point
    assert np.all(lo > 1.0) and np.all(hi - lo > 1.0)
    tau_rest = box.C + np.einsum("nmk,nk->nm", box.D, eta)
    assert np.all(np.any(np.abs(tau_rest) > box.rad0, axis=1))
    assert np.allclose(xmin, lo, rtol=1e-7, atol=1e-9)
    assert np.allclose(xmax, hi, rtol=1e-7, atol=1e-9)
    # the upper-only mode still detects that the interval is non-empty
    _, xmax_only = x_interval(fix_eta(box, eta), CAP2, lower=False)
    assert np.allclose(xmax_only, hi, rtol=1e-7, atol=1e-9)


def test_an_empty_interval_is_reported_empty(greedy):
    """Past the MVC-maximising η (scale > 1) the interval closes: xmin > xmax exactly
    where HiGHS finds no admissible ṡ² (every third point here; 0.8 η elsewhere)."""
    pb, box, eta = greedy
    eta = np.where((np.arange(pb.N) % 3 == 0)[:, None], 1.2, 0.8) * eta
    xmin, xmax = x_interval(fix_eta(box, eta), CAP2)
    lp = [_lp_interval(box, eta, i) for i in range(pb.N)]
    empty_lp = np.array([v is None for v in lp])
    assert empty_lp.any() and not empty_lp.all()
    assert np.array_equal(xmin > xmax, empty_lp)
    ok = ~empty_lp
    lo = np.array([v[0] for v in np.array(lp, dtype=object)[ok]])
    assert np.allclose(xmin[ok], lo, rtol=1e-7, atol=1e-9)
