"""The admissible s̈ range of one-sided rows at given ṡ² (``sddot_bounds``), and the
same rows at several ṡ² at once (``sddot_bounds_at``: the cut solver of a payload set
asks two or three at a time). The oracle walks every point and row by hand: a row with
``gu > 0`` bounds s̈ from above by ``−(gx x + g0)/gu``, one with ``gu < 0`` from
below, one without s̈ empties the range where it is violated (beyond 1e-9 of its
size). Planted one-line bugs (:data:`MUTATIONS`) must fail.
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import numpy as np
import pytest

from colift import build_problem, load_scenario
from colift.native import PASSES
from colift.problem.boxes import torque_box
from colift.topp import rows as rows_mod
from colift.topp.rows import Rows, fix_eta


def _by_hand(r: Rows, x: np.ndarray) -> np.ndarray:
    N, m = r.gu.shape
    out = np.empty((N, 2))
    for i in range(N):
        lo, hi = -np.inf, np.inf
        for j in range(m):
            gu, rhs = r.gu[i, j], -(r.gx[i, j] * x[i] + r.g0[i, j])
            if gu > 0:
                hi = min(hi, rhs / gu)
            elif gu < 0:
                lo = max(lo, rhs / gu)
            elif rhs < -1e-9 * (1 + abs(r.g0[i, j])):
                lo, hi = np.inf, -np.inf
                break
        out[i] = lo, hi
    return out


def _rows() -> list[tuple[Rows, list[np.ndarray]]]:
    """Torque rows (η = 0) of paper's uncertain panel and of two UR5s, each with
    rows without s̈ (one violated at some points) and an infinite bound, and a few
    ṡ² per point (zero, moderate, too fast)."""
    rng = np.random.default_rng(5)
    out = []
    for name, fast in (("paper-uncertain", 30.0), ("ur5-pair", 300.0)):
        pb = build_problem(load_scenario(name).with_grid(41))
        r = fix_eta(torque_box(pb), None)
        N = r.gu.shape[0]
        z = np.zeros((N, 1))
        g0 = rng.uniform(-1.0, 0.2, (N, 1))  # violated where > 0 (at x = 0)
        extra = Rows(gu=np.hstack([z, z]), gx=np.hstack([z + 1.0, z]), g0=np.hstack([-z - 50, g0]))
        r = Rows.stack(r, extra)
        r.g0[3, 0] = -np.inf  # a row that never binds
        xs = [np.zeros(N), rng.uniform(0.0, fast, N), np.full(N, 10 * fast)]
        out.append((r, xs))
    return out


@pytest.fixture(scope="module")
def cases():
    return _rows()


@pytest.mark.parametrize("backend", ["python"] + (["c"] if PASSES else []))
def test_the_s_ddot_range_is_every_rows_by_hand(cases, backend) -> None:
    """At each ṡ² alone and at all of them at once, in numpy and compiled: the ranges
    walked row by row (to the bit: the same quotients, and a minimum and maximum of
    them)."""
    for r, xs in cases:
        many = rows_mod.sddot_bounds_at(r.gu, r.gx, r.g0, xs, backend)
        assert len(many) == len(xs)
        for x, b in zip(xs, many, strict=True):
            want = _by_hand(r, x)
            np.testing.assert_array_equal(b, want)
            one = rows_mod.sddot_bounds(r.gu, r.gx, r.g0, x, backend)
            np.testing.assert_array_equal(one, want)
        assert any((b[:, 0] > b[:, 1]).any() for b in many)  # some range is empty
        assert any((b[:, 0] <= b[:, 1]).any() for b in many)  # and some is not


MUTATIONS = {
    "upper and lower rows swapped": ("up, down = gu > 0, gu < 0", "up, down = gu < 0, gu > 0"),
    "rows without s̈ never violated": (
        "flat = np.where(gu == 0, -1e-9 * (1 + np.abs(g0)), -np.inf)",
        "flat = np.where(gu == 0, -np.inf, -np.inf)",
    ),
    "every row tested as one without s̈": (
        "flat = np.where(gu == 0, -1e-9 * (1 + np.abs(g0)), -np.inf)",
        "flat = -1e-9 * (1 + np.abs(g0))",
    ),
    "the first ṡ² used for all": (
        "rhs = -(gx * x[:, None] + g0)",
        "rhs = -(gx * xs[0][:, None] + g0)",
    ),
}


def _mutant(old: str, new: str) -> types.ModuleType:
    src = Path(rows_mod.__file__).read_text()
    assert src.count(old) == 1, old
    name = "colift.topp._rows_mutant"
    mod = types.ModuleType(name)
    mod.__package__ = "colift.topp"
    sys.modules[name] = mod
    try:
        exec(compile(src.replace(old, new), rows_mod.__file__, "exec"), mod.__dict__)
    finally:
        del sys.modules[name]
    return mod


@pytest.mark.parametrize("bug", list(MUTATIONS))
def test_a_planted_bug_is_caught(bug, cases) -> None:
    mod = _mutant(*MUTATIONS[bug])
    with pytest.raises(AssertionError):
        for r, xs in cases:
            # (the numpy code, where the mutations are)
            got = mod.sddot_bounds_at(r.gu, r.gx, r.g0, xs, "python")
            for x, b in zip(xs, got, strict=True):
                np.testing.assert_array_equal(b, _by_hand(r, x))
