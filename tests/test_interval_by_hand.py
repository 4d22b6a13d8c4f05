"""The admissible set of ``ṡ²`` at a point (eq. 24) and the row pruning, on rows built
by hand or at random, against brute force: ``x`` is admissible where some ``s̈``
satisfies every row, i.e. where the largest lower bound on ``s̈`` is at most the
smallest upper bound (and every zero-inertia row holds)."""

from __future__ import annotations

import numpy as np
import pytest

from colift.topp.interval import prune, x_interval
from colift.topp.rows import Rows

BACKENDS = ["c", "python"]


def _rows(*lines: tuple[float, float, float]) -> Rows:
    """One point's rows ``gu·u + gx·x + g0 ≤ 0`` (1, m)."""
    a = np.array(lines, dtype=float).T[:, None, :]
    return Rows(gu=a[0], gx=a[1], g0=a[2])


def _gap(rows: Rows, x: np.ndarray) -> np.ndarray:
    """Brute force, (N, X): ``min upper − max lower`` on ``s̈`` at every ``x``, ``-inf``
    where a zero-inertia row fails."""
    gu, gx, g0 = (a[:, None, :] for a in (rows.gu, rows.gx, rows.g0))
    X = x[None, :, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = -(gx * X + g0) / gu
    up = np.where(gu > 0, bound, np.inf).min(axis=2)
    lo = np.where(gu < 0, bound, -np.inf).max(axis=2)
    zero_ok = np.where(gu == 0, gx * X + g0 <= 1e-12, True).all(axis=2)
    return np.where(zero_ok, up - lo, -np.inf)


@pytest.mark.parametrize("backend", BACKENDS)
def test_contradictory_rows_that_do_not_depend_on_speed_admit_nothing(backend):
    """``s̈ ≤ −1`` and ``s̈ ≥ 1`` at every speed: the gap is −2 with slope 0."""
    xmin, xmax = x_interval(_rows((1.0, 0.0, 1.0), (-1.0, 0.0, 1.0)), 100.0, backend=backend)
    assert xmin[0] > xmax[0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_slack_zero_inertia_row_leaves_the_lower_end_at_rest(backend):
    """``s̈ ≤ 10 − x``, ``s̈ ≥ −10`` and the zero-inertia row ``x ≥ −5`` (never binding):
    by hand ``x ∈ [0, 20]``; ``ṡ² < 0`` is no speed."""
    rows = _rows((1.0, 1.0, -10.0), (-1.0, 0.0, -10.0), (0.0, -1.0, -5.0))
    xmin, xmax = x_interval(rows, 100.0, backend=backend)
    assert xmin[0] == 0.0
    assert xmax[0] == pytest.approx(20.0, rel=1e-12)


@pytest.mark.parametrize("backend", BACKENDS)
def test_random_rows_against_brute_force_and_pruning_keeps_the_gap(backend):
    """40 points of 12 random rows each: ``[xmin, xmax]`` is where the brute-force gap is
    ≥ 0 (to the grid's spacing), and the pruned rows have the same gap everywhere in it."""
    rng = np.random.default_rng(7)
    N, m = 40, 12
    gu = rng.choice([-1.0, 1.0], size=(N, m)) * rng.uniform(0.5, 2.0, (N, m))
    gx = rng.uniform(-1.0, 1.0, (N, m))
    g0 = -rng.uniform(1.0, 10.0, (N, m))  # x = 0, u = 0 admissible: the set is non-empty
    rows = Rows(gu, gx, g0)
    xmin, xmax = x_interval(rows, 1e3, backend=backend)
    xs = np.linspace(0.0, 1e3, 20001)
    ok = _gap(rows, xs) >= 0.0
    h = xs[1] - xs[0]
    for i in range(N):
        inside = xs[ok[i]]
        assert xmin[i] == pytest.approx(inside.min(), abs=h)
        assert xmax[i] == pytest.approx(inside.max(), abs=h)
    pr = prune(rows, (xmin, xmax))
    for i in range(N):
        x = np.linspace(xmin[i], xmax[i], 401)
        one = Rows(rows.gu[i : i + 1], rows.gx[i : i + 1], rows.g0[i : i + 1])
        mine = Rows(pr.gu[i : i + 1], pr.gx[i : i + 1], pr.g0[i : i + 1])
        np.testing.assert_allclose(_gap(mine, x), _gap(one, x), rtol=0, atol=1e-9)
