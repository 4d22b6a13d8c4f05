"""Hostile LPs for the banded interior point solver (colift.topp.banded_lp): the shapes an
LP can take that the random banded LPs of tests/test_banded_lp.py never do (no inequality
row, no kept column, no row at all, NaN, bounds no real value meets, rows of explicit
zeros), each against HiGHS or a hand derivation; and one solver reused over LPs whose
pattern differs in one thing only."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from test_banded_lp import highs, random_lp, violation

from colift.topp import banded_lp as B

INF = np.inf
pytestmark = pytest.mark.filterwarnings("error")  # an overflow on the way is a failure too


def solve(c, A, rl, ru, lo, hi, block, solver=None):
    c, rl, ru, lo, hi = (np.asarray(v, dtype=float) for v in (c, rl, ru, lo, hi))
    return (solver or B.BandedLP()).solve(c, sp.csr_matrix(A), rl, ru, lo, hi, block)


def test_equality_rows_and_free_columns_only():
    """No inequality row at all (``G`` empty): ``min x₀ + 2x₁``, ``x₀ + x₁ = 1``,
    ``x₀ − x₁ = 0``, both free; by hand ``x = (½, ½)``, objective 3/2. Was a crash (no
    pair of ``G`` entries to concatenate), then ``μ = 0/0``."""
    res = solve([1, 2], [[1, 1], [1, -1]], [1, 0], [1, 0], [-INF, -INF], [INF, INF], [0, 0])
    assert res.status == "optimal", res
    assert res.z == pytest.approx([0.5, 0.5], abs=1e-8)


def test_every_column_fixed():
    """No kept column: ``z`` is the fixed values (optimal, no iteration) where the rows
    hold (``x₀ + x₁ = 2 ≤ 3``), infeasible where one does not (``x₀ + x₁ = 2 ≤ 1``)."""
    A, lo = [[1, 1]], [1, 1]
    ok = solve([1, 1], A, [-INF], [3], lo, lo, [0, 0])
    assert ok.status == "optimal" and np.array_equal(ok.z, [1.0, 1.0])
    assert solve([1, 1], A, [-INF], [1], lo, lo, [0, 0]).status == "infeasible"


def test_no_rows_at_all():
    """``A`` with no row (nor entry), columns boxed in ``[0, 1]``: ``min x₀ − x₁`` is at
    ``(0, 1)`` by hand. Was an IndexError (a bound's entry index −1 into an empty
    ``A.data``)."""
    res = solve([1, -1], sp.csr_matrix((0, 2)), [], [], [0, 0], [1, 1], [0, 1])
    assert res.status == "optimal", res
    assert res.z == pytest.approx([0.0, 1.0], abs=1e-8)


BASE = dict(c=[-1.0, -1.0], A=[[1.0, 1.0]], rl=[-INF], ru=[1.0], lo=[-2.0, -2.0], hi=[2.0, 2.0])


@pytest.mark.parametrize(
    ("field", "index"),
    [("c", 0), ("A", 0), ("rl", 0), ("ru", 0), ("lo", 0), ("hi", 1)],
)
def test_a_nan_anywhere_is_invalid_not_optimal(field, index):
    """A NaN in the cost, a coefficient, a row's or a column's bound: status ``invalid``,
    no ``z``, no iteration. Before: a NaN cost was "optimal" at iteration 0 with
    ``z = 0`` (``max(0, nan, nan)`` is 0), a NaN ``ru`` silently dropped the row
    ("optimal", −4, where the row says ≤ 1)."""
    d = {k: np.array(v, dtype=float) for k, v in BASE.items()}
    d[field].flat[index] = np.nan
    res = solve(d["c"], d["A"], d["rl"], d["ru"], d["lo"], d["hi"], [0, 0])
    assert (res.status, res.z, res.iterations) == ("invalid", None, 0)


def test_an_infinite_cost_or_coefficient_is_invalid():
    """``c₁ = −∞`` or ``A₀₁ = −∞``: no LP to solve (HiGHS refuses it too)."""
    for field in ("c", "A"):
        d = {k: np.array(v, dtype=float) for k, v in BASE.items()}
        d[field].flat[1] = -INF
        res = solve(d["c"], d["A"], d["rl"], d["ru"], d["lo"], d["hi"], [0, 0])
        assert res.status == "invalid" and res.z is None


@pytest.mark.parametrize("field", ["c", "rl", "ru", "lo", "hi", "block"])
def test_an_array_whose_size_does_not_match_a_is_invalid(field):
    """One entry too many in one array: ``invalid``, not an LP silently cut to size
    (before: a cost or a ``block`` one too long was "optimal", a row bound too many a
    broadcasting ValueError)."""
    d = {k: np.array(v, dtype=float) for k, v in BASE.items()}
    d["block"] = np.array([0, 0])
    d[field] = np.append(d[field], d[field][-1])
    res = B.BandedLP().solve(
        d["c"], sp.csr_matrix(d["A"]), d["rl"], d["ru"], d["lo"], d["hi"], d["block"]
    )
    assert (res.status, res.z) == ("invalid", None)


@pytest.mark.parametrize(
    ("rl", "ru", "lo", "hi"),
    [
        ([2.0], [1.0], [-2, -2], [2, 2]),  # rl > ru
        ([INF], [INF], [-2, -2], [2, 2]),  # a row "equal" to +∞
        ([-INF], [-INF], [-2, -2], [2, 2]),  # ... or to −∞
        ([-INF], [1.0], [1, -2], [0, 2]),  # lo > hi
        ([-INF], [1.0], [INF, -2], [INF, 2]),  # a column fixed at +∞
        ([-INF], [1.0], [-2, -2], [2, -INF]),  # hi = −∞
    ],
)
def test_bounds_that_no_real_value_meets_are_infeasible_up_front(rl, ru, lo, hi):
    """By hand no real ``z`` meets them: ``infeasible`` at 0 iterations (before: 100
    iterations into NaN with overflow warnings, or "singular"); HiGHS agrees it has no
    optimum."""
    res = solve([1, 1], [[1, 1]], rl, ru, lo, hi, [0, 0])
    assert (res.status, res.z, res.iterations) == ("infeasible", None, 0)


@pytest.mark.parametrize(("rl", "ru"), [([-INF, -INF], [-1.0, 1.0]), ([1.0, -INF], [1.0, 1.0])])
def test_a_row_of_explicit_zeros_that_cannot_hold_is_infeasible(rl, ru):
    """Row 0 stores one explicit zero (``0·x₀``): ``0 ≤ −1`` or ``0 = 1`` cannot hold,
    whatever ``x``: ``infeasible`` at once (before: 100 iterations, overflowing)."""
    A = sp.csr_matrix(([0.0, 1.0], ([0, 1], [0, 1])), shape=(2, 2))
    assert A.nnz == 2
    res = solve([1, 1], A, rl, ru, [0, 0], [5, 5], [0, 0])
    assert (res.status, res.z, res.iterations) == ("infeasible", None, 0)
    ok = solve([1, 1], A, [-INF, -INF], [0.0, 1.0], [0, 0], [5, 5], [0, 0])  # 0 ≤ 0 holds
    assert ok.status == "optimal" and ok.z == pytest.approx([0.0, 0.0], abs=1e-8)


def test_a_nan_met_on_the_way_is_never_optimal():
    """The stopping test itself: a scaled LP whose cost went NaN (as an overflow would
    make it) at a start whose primal residual is 0 must not stop "optimal" (``max()``
    returns its first argument past a NaN: ``max(0.0, nan, nan) == 0.0``)."""
    c, A, rl, ru, lo, hi, block = random_lp(2, nb=4)
    A = sp.csr_matrix(A)
    st = B._Structure(B._key(A, rl, ru, lo, hi, block))
    lp = B._scaled(st, c, A, rl, ru, lo, hi)
    lp = dataclasses.replace(lp, c=np.full_like(lp.c, np.nan), g=np.abs(lp.g) + 1.0, f=0 * lp.f)
    with np.errstate(all="ignore"):
        _, _, status, _ = B._iterate(st, lp, 1e-9, 3)
    assert status != "optimal"


def highs_or_none(c, A, rl, ru, lo, hi) -> float | None:
    """HiGHS's optimum, ``None`` where it finds none."""
    try:
        return highs(c, A, rl, ru, lo, hi)[0]
    except AssertionError:
        return None


def _variant(name: str, lp: tuple, z0: np.ndarray) -> tuple:
    """``lp`` with one thing of its pattern or of its fixed values changed; feasible
    (``z0``, the first optimum, meets it) except where a fixed value moves."""
    c, A, rl, ru, lo, hi, block = (v.copy() for v in lp)
    az = A @ z0
    fixed, eq = lo == hi, rl == ru
    j, i = np.flatnonzero(fixed)[0], np.flatnonzero(~eq & np.isfinite(rl) & np.isfinite(ru))[0]
    if name == "fixed value":
        lo[j] = hi[j] = lo[j] + 0.01
    elif name == "fixed to free":
        lo[j] -= 0.5
    elif name == "bound to infinite":
        k = np.flatnonzero(np.isfinite(lo) & ~fixed & (c > 0) & np.isfinite(hi))[0]
        hi[k] = INF
    elif name == "lower bound to infinite":
        k = np.flatnonzero(np.isfinite(lo) & ~fixed & (c < 0) & np.isfinite(hi))[0]
        lo[k] = -INF
    elif name == "free row to equality":  # each of these changes one mask of the key
        k = np.flatnonzero(np.isinf(rl) & np.isinf(ru))[0]
        rl[k] = ru[k] = az[k]
    elif name == "row gains an upper side":
        k = np.flatnonzero(np.isinf(ru))[0]
        ru[k] = az[k] + 1.0
    elif name == "row gains a lower side":
        k = np.flatnonzero(np.isinf(rl))[0]
        rl[k] = az[k] - 1.0
    elif name == "two-sided row to equality":
        rl[i] = ru[i] = az[i]
    elif name == "equality to row":
        ru[np.flatnonzero(eq)[0]] += 1.0
    elif name == "one more column":  # in no row, in [0, 1], cost −1: the optimum −1
        A = sp.hstack([A, sp.csr_matrix((A.shape[0], 1))]).tocsr()
        c, lo, hi = np.append(c, -1.0), np.append(lo, 0.0), np.append(hi, 1.0)
        block = np.append(block, block.max())
    return c, A, rl, ru, lo, hi, block


@pytest.fixture(scope="module")
def small_lp():
    c, A, rl, ru, lo, hi, block = random_lp(4, nb=8)
    return c, sp.csr_matrix(A), rl, ru, lo, hi, block


@pytest.mark.parametrize(
    "name",
    ["fixed value", "fixed to free", "bound to infinite", "lower bound to infinite",
     "free row to equality", "row gains an upper side", "row gains a lower side",
     "two-sided row to equality", "equality to row", "one more column"],
)
def test_a_reused_solver_solves_the_changed_lp_as_a_fresh_one(small_lp, name):
    """One solver, the LP and then a variant (:func:`_variant`): the variant's optimum is
    HiGHS's (or neither finds one), its ``z`` feasible to 1e-9; the structure is kept
    exactly when only a fixed value changed (a key that missed a mask, or a structure
    that kept a fixed value, fails here)."""
    solver = B.BandedLP()
    first = solver.solve(*small_lp)
    assert first.status == "optimal"
    st = solver._st
    c, A, rl, ru, lo, hi, block = _variant(name, small_lp, first.z)
    res = solver.solve(c, A, rl, ru, lo, hi, block)
    assert (solver._st is st) == (name == "fixed value")
    ref = highs_or_none(c, A, rl, ru, lo, hi)
    if ref is None:
        assert res.status != "optimal"
        return
    assert res.status == "optimal", res
    assert float(c @ res.z) == pytest.approx(ref, rel=0, abs=1e-8 * (1 + abs(ref)))
    assert violation(res.z, A, rl, ru, lo, hi) <= 1e-9
    fixed = lo == hi
    assert np.array_equal(res.z[fixed], lo[fixed])
    if name == "one more column":
        assert float(c @ res.z) == pytest.approx(float(small_lp[0] @ first.z) - 1.0, abs=1e-7)


def test_degenerate_lps_match_highs():
    """Duplicated equality rows (``E`` rank-deficient), an equality row repeated as an
    inequality, an equality on a bounded column at its bound, blocks not contiguous
    (labels 0, 7, 3) and int inputs: HiGHS's optimum."""
    cases = [
        ([1, 2], [[1, 1], [1, 1]], [1, 1], [1, 1], [0, 0], [5, 5], [0, 7]),
        ([-1, -2], [[1, 1], [1, 1]], [1, -INF], [1, 1], [0, 0], [5, 5], [7, 0]),
        ([1, 2], [[1, 0], [0, 1]], [1, 0], [1, INF], [1, 0], [2, 5], [3, 0]),
    ]
    for c, A, rl, ru, lo, hi, block in cases:
        args = tuple(np.asarray(v, dtype=float) for v in (c, A, rl, ru, lo, hi))
        ref, _ = highs(*args)
        res = B.BandedLP().solve(
            np.array(c), np.array(A), np.asarray(rl, float), np.asarray(ru, float),
            np.array(lo), np.array(hi), np.array(block),
        )
        assert res.status == "optimal", (c, A, res)
        assert float(args[0] @ res.z) == pytest.approx(ref, abs=1e-8 * (1 + abs(ref)))
        assert violation(res.z, sp.csr_matrix(args[1]), *args[2:]) <= 1e-9


def test_an_unbounded_lp_is_not_optimal():
    """``min −x₀ − x₁``, ``x₀ − x₁ ≤ 1``, ``x ≥ 0``: unbounded (``x₀ = x₁ → ∞``), so no
    ``z``; HiGHS finds no optimum either."""
    args = ([-1.0, -1.0], [[1.0, -1.0]], [-INF], [1.0], [0.0, 0.0], [INF, INF])
    assert highs_or_none(*(np.asarray(v, dtype=float) for v in args)) is None
    with np.errstate(all="ignore"):
        res = solve(*args, [0, 0])
    assert res.status != "optimal" and res.z is None


@pytest.mark.parametrize("far", [B.MAX_BAND, B.MAX_BAND + 1])
def test_the_widest_band_solved_is_max_band(far):
    """Columns ``0 … far`` each their own block, one row ``x₀ + x_far ≥ 1`` (half-bandwidth
    ``far`` exactly), ``0 ≤ x ≤ 1``, ``min Σ (k + 1) x_k``: by hand ``x₀ = 1``, the rest 0,
    solved at ``MAX_BAND``, refused as ``too_wide`` one past it (an off-by-one in the
    refusal fails)."""
    n = far + 1
    A = sp.csr_matrix(([1.0, 1.0], ([0, 0], [0, far])), shape=(1, n))
    c = np.arange(1.0, n + 1)
    res = solve(c, A, [1.0], [INF], np.zeros(n), np.ones(n), np.arange(n))
    if far > B.MAX_BAND:
        assert (res.status, res.z) == ("too_wide", None)
    else:
        assert res.status == "optimal", res
        assert res.z == pytest.approx(np.eye(n)[0], abs=1e-8)


@pytest.mark.xfail(
    strict=True,
    reason="a zero pivot: the row's weight (~1e9 near the optimum) swamps ρ = 1e-13 and the "
    "bound weights in the 2×2 block [a b; b a] of its two columns, so gbtrf finds it "
    "singular; the caller's HiGHS takes the LP (a regularisation change is the algorithm's)",
)
def test_a_degenerate_lp_with_a_non_unique_optimum_is_solved():
    """``min x₀ + x₁ + x₂``, ``x₀ + x₂ ≥ 1``, ``0 ≤ x ≤ 1`` (blocks 0, 1, 2): by hand the
    optimum 1 on the face ``x₀ + x₂ = 1``, ``x₁ = 0``; the solver ends "singular" at
    iteration 4 with every residual below 1e-7."""
    A = sp.csr_matrix(([1.0, 1.0], ([0, 0], [0, 2])), shape=(1, 3))
    res = solve(np.ones(3), A, [1.0], [INF], np.zeros(3), np.ones(3), np.arange(3))
    assert res.status == "optimal", res
    assert float(res.z.sum()) == pytest.approx(1.0, abs=1e-8)


def _peak(fn) -> int:
    """The peak of the memory ``tracemalloc`` traces (numpy's buffers included) in ``fn``."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_memory_grows_linearly_and_a_too_wide_band_takes_none():
    """Four times the blocks take at most ~4× the peak memory (a dense ``n × n`` or
    ``nnz × nnz`` array anywhere would take 16×): bounded by 6×. A pattern of half-bandwidth
    ~600 is refused before its band (``(3·bw + 1)·n`` floats, over 7 MB here) exists: the
    refusal's peak stays under a tenth of that."""
    small, big = random_lp(7, nb=60), random_lp(7, nb=240)
    p_small = _peak(lambda: B.solve_banded_lp(*small))
    p_big = _peak(lambda: B.solve_banded_lp(*big))
    assert p_big < 6 * p_small, (p_small, p_big)
    c, A, rl, ru, lo, hi, block = random_lp(5, nb=200)
    first, last = np.flatnonzero(block == 0)[0], np.flatnonzero(block == 199)[0]
    wide = sp.csr_matrix(([1.0, 1.0], ([0, 0], [first, last])), shape=(1, A.shape[1]))
    A2 = sp.vstack([A, wide]).tocsr()
    args = (c, A2, np.append(rl, -INF), np.append(ru, 1e9), lo, hi, block)
    out = []
    p_wide = _peak(lambda: out.append(B.solve_banded_lp(*args)))
    assert out[0].status == "too_wide"
    bw = 3 * 198 - int((lo == hi).sum())  # at least the kept columns of blocks 1 … 198
    assert bw > 500
    assert p_wide < 0.1 * (3 * bw + 1) * A.shape[1] * 8, p_wide
