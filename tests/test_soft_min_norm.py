"""The soft min-norm η where no η satisfies every row (an interval's end with its own
s̈, issue 19's payload sets): ``_soft_min_norm`` builds the QPs of all such points at
once. Its oracle is the QP built point by point, as written before the batching (rows
relaxed by ``v`` times their scale, the two sides of a row as two one-sided rows, rows
of zero width kept hard), solved by daqp: the same η to the bit, planar and spatial,
with and without such hard rows. Planted one-line bugs (:data:`MUTATIONS`) must fail.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import daqp
import numpy as np
import pytest

from colift import build_problem, load_scenario
from colift.problem.boxes import limit_boxes, torque_box
from colift.strategies import optimal
from colift.topp.rows import BoxRows

BIG = 1e30


def _by_hand(A, bl, bu, scale):
    """One point's soft QP as the single-point code built it."""
    m, k = A.shape
    sc = np.maximum(scale, 1.0)
    sc = np.where(bu - bl <= 4 * optimal.ETA_SLACK * sc, 0.0, sc)
    inf = np.isinf(bl) | (bl <= -BIG)
    sup = np.isinf(bu) | (bu >= BIG)
    Ab = np.hstack([A, np.zeros((m, 1))])
    A2 = np.vstack([Ab, Ab]).copy()
    A2[:m, k] = sc
    A2[m:, k] = -sc
    upper = np.concatenate([np.full(m, BIG), np.where(sup, BIG, bu)])
    lower = np.concatenate([np.where(inf, -BIG, bl), np.full(m, -BIG)])
    H = np.diag(np.append(np.ones(k), optimal.SOFT_WEIGHT))
    sol, _, flag, _ = daqp.solve(
        H, np.zeros(k + 1), A2, upper, lower, np.zeros(2 * m, dtype=np.int32)
    )
    return None if flag < 1 else np.asarray(sol[:k])


def _infeasible(name: str, limits: dict, big: float) -> tuple[np.ndarray, ...]:
    """The bounds of min_norm_eta's QP (as it forms them) at random fast points of a
    payload-free problem, where daqp finds no η: D (n, m, k), bl, bu, scale (n, m)."""
    sc = load_scenario(name).with_grid(41)
    pb = build_problem(sc.with_limits(**limits) if limits else sc)
    lim = limit_boxes(pb)
    box = torque_box(pb) if lim is None else BoxRows.stack(torque_box(pb), lim)
    rng = np.random.default_rng(7)
    u, x = rng.uniform(-40.0, 40.0, pb.N) * big, rng.uniform(0.0, 60.0, pb.N) * big
    y0 = box.value(u, x, None)
    lo, hi = box.bounds(x)
    scale = np.maximum(np.abs(lo), np.abs(hi))
    scale = np.where(np.isfinite(scale), scale, 1.0)
    slack = optimal.ETA_SLACK * np.maximum(scale, 1.0)
    bl = np.where(np.isfinite(lo), lo - y0 - slack, -BIG)
    bu = np.where(np.isfinite(hi), hi - y0 + slack, BIG)
    H, f = np.eye(box.D.shape[2]), np.zeros(box.D.shape[2])
    sense = np.zeros(box.D.shape[1], dtype=np.int32)
    bad = [
        i
        for i in range(pb.N)
        if daqp.solve(H, f, np.ascontiguousarray(box.D[i]), bu[i].copy(), bl[i].copy(), sense)[2]
        < 1
    ]
    assert len(bad) >= 5
    i = np.array(bad)
    return box.D[i], bl[i], bu[i], scale[i]


CASES = {
    "planar": ("paper", {}, 1.0),
    "planar, internal force 0 (hard rows)": ("paper", {"internal_force": 0.0}, 1.0),
    "spatial": ("ur5-pair", {}, 5.0),
}


@pytest.fixture(scope="module", params=list(CASES))
def points(request):
    return _infeasible(*CASES[request.param])


def _same(soft, D, bl, bu, scale) -> None:
    got = soft(D, bl, bu, scale)
    assert len(got) == D.shape[0]
    for j, g in enumerate(got):
        want = _by_hand(D[j], bl[j], bu[j], scale[j])
        assert (g is None) == (want is None)
        if want is not None:
            assert np.isfinite(want).all()
            np.testing.assert_array_equal(g, want)


def test_the_batched_soft_qps_are_each_points_own(points) -> None:
    """Every point's η is the one of its own QP, to the bit."""
    _same(optimal._soft_min_norm, *points)


#: one-line mutations of colift/strategies/optimal.py's _soft_min_norm
MUTATIONS = {
    "the upper sides relaxed the wrong way": ("A2[:, m:, k] = -sc", "A2[:, m:, k] = sc"),
    "the upper sides without the row": ("A2[:, m:, :k] = A", "A2[:, m:, :k] = 0.0"),
    "zero-width rows relaxed too": (
        "sc = np.where(bu - bl <= 4 * ETA_SLACK * sc, 0.0, sc)",
        "sc = np.where(bu - bl <= 4 * ETA_SLACK * sc, sc, sc)",
    ),
    "the lower bounds of the wrong side": (
        "lower = np.concatenate([np.where(inf, -_BIG, bl), np.full((n, m), -_BIG)], axis=1)",
        "lower = np.concatenate([np.full((n, m), -_BIG), np.where(inf, -_BIG, bl)], axis=1)",
    ),
}


def _mutant(old: str, new: str) -> types.ModuleType:
    src = Path(optimal.__file__).read_text()
    assert src.count(old) == 1, old
    name = "colift.strategies._optimal_mutant"
    mod = types.ModuleType(name)
    mod.__package__ = "colift.strategies"
    sys.modules[name] = mod  # (its dataclasses look their module up)
    try:
        exec(compile(src.replace(old, new), optimal.__file__, "exec"), mod.__dict__)
    finally:
        del sys.modules[name]
    return mod


@pytest.mark.parametrize("bug", list(MUTATIONS))
def test_a_planted_bug_is_caught(bug) -> None:
    pts = _infeasible(*CASES["planar, internal force 0 (hard rows)"])
    mod = _mutant(*MUTATIONS[bug])  # (outside: a line not found must fail)
    with pytest.raises(AssertionError):
        _same(mod._soft_min_norm, *pts)
