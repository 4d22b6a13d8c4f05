"""The banded interior point LP solver (colift.topp.banded_lp) against HiGHS (highspy) as
the oracle, on random LPs whose rows each read two neighbouring blocks of columns, and
its Newton matrix against a dense one assembled independently."""

from __future__ import annotations

import highspy
import numpy as np
import pytest
import scipy.sparse as sp

from colift.topp import banded_lp as B


def random_lp(seed: int, nb: int = 40, b: int = 3, per: int = 5, scale_rows: bool = True):
    """Rows each reading some columns of blocks ``i`` and ``i + 1`` (columns shuffled, so
    that the solver must order them), an equality row per block pair, one-sided,
    two-sided and unbounded rows, fixed, free, half- and fully bounded columns; feasible
    by construction (bounds around a point ``z*``), bounded (each column's cost pushes it
    towards a finite bound, or is zero)."""
    rng = np.random.default_rng(seed)
    n = nb * b
    place = rng.permutation(n)  # column place[k] is the k-th column in block order
    block = np.empty(n, dtype=int)
    block[place] = np.repeat(np.arange(nb), b)
    zs = rng.normal(size=n)
    rows, cols, vals, rl, ru = [], [], [], [], []
    r = 0
    for i in range(nb - 1):
        window = place[i * b : (i + 2) * b]
        for kind in range(per + 1):
            k = int(rng.integers(2, 2 * b + 1))
            c = rng.choice(window, size=k, replace=False)
            v = rng.normal(size=k) * (10.0 ** rng.uniform(-2, 2) if scale_rows else 1.0)
            rows += [r] * k
            cols += list(c)
            vals += list(v)
            az = float(v @ zs[c])
            if kind == per:  # the equality row of this pair
                rl.append(az)
                ru.append(az)
            else:
                lo_gap, hi_gap = rng.uniform(0.05, 1.0, 2) * abs(v).max()
                side = rng.integers(4)  # both, upper only, lower only, none
                rl.append(az - lo_gap if side in (0, 2) else -np.inf)
                ru.append(az + hi_gap if side in (0, 1) else np.inf)
            r += 1
    A = sp.csr_matrix((vals, (rows, cols)), shape=(r, n))
    lo = zs - rng.uniform(0.1, 1.0, n)
    hi = zs + rng.uniform(0.1, 1.0, n)
    c = rng.normal(size=n)
    kind = rng.integers(10, size=n)
    lo[kind == 0] = -np.inf  # half bounded: pushed up
    c[kind == 0] = -np.abs(c[kind == 0])
    hi[kind == 1] = np.inf  # half bounded: pushed down
    c[kind == 1] = np.abs(c[kind == 1])
    lo[kind == 2], hi[kind == 2], c[kind == 2] = -np.inf, np.inf, 0.0  # free
    lo[kind == 3] = hi[kind == 3] = zs[kind == 3]  # fixed
    return c, A, np.array(rl), np.array(ru), lo, hi, block


def highs(c, A, rl, ru, lo, hi) -> tuple[float, np.ndarray]:
    big = highspy.kHighsInf
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    lp = highspy.HighsLp()
    A = sp.csc_matrix(A)
    lp.num_col_, lp.num_row_ = A.shape[1], A.shape[0]
    lp.col_cost_ = c
    lp.col_lower_, lp.col_upper_ = np.clip(lo, -big, big), np.clip(hi, -big, big)
    lp.row_lower_, lp.row_upper_ = np.clip(rl, -big, big), np.clip(ru, -big, big)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_ = A.indptr, A.indices
    lp.a_matrix_.value_ = A.data
    h.passModel(lp)
    h.run()
    assert h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    return h.getInfo().objective_function_value, np.asarray(h.getSolution().col_value)


def violation(z, A, rl, ru, lo, hi) -> float:
    Az = A @ z
    return float(max((Az - ru).max(), (rl - Az).max(), (z - hi).max(), (lo - z).max()))


@pytest.mark.parametrize("seed", range(6))
def test_random_banded_lps_match_highs(seed):
    """The optimum of HiGHS to 1e-8 (relative to the objective's scale), feasible to
    1e-9 in every row and bound, fixed columns at their values exactly."""
    c, A, rl, ru, lo, hi, block = random_lp(seed)
    ref, _ = highs(c, A, rl, ru, lo, hi)
    res = B.solve_banded_lp(c, A, rl, ru, lo, hi, block)
    assert res.status == "optimal", res
    assert float(c @ res.z) == pytest.approx(ref, rel=0, abs=1e-8 * (1 + abs(ref)))
    assert violation(res.z, A, rl, ru, lo, hi) <= 1e-9
    fixed = lo == hi
    assert fixed.any()
    assert np.array_equal(res.z[fixed], lo[fixed])


def test_one_solver_reuses_its_structure_and_rebuilds_it_for_another_pattern():
    """A sequence of LPs of one pattern with new values is solved as each one alone; a
    different pattern (another finite bound) builds a new structure."""
    solver = B.BandedLP()
    c, A, rl, ru, lo, hi, block = random_lp(11)
    first = solver.solve(c, A, rl, ru, lo, hi, block)
    st = solver._st
    A2 = A.copy()
    A2.data = A2.data * (1 + 0.1 * np.sin(np.arange(A2.nnz)))
    rl2, ru2 = rl.copy(), ru.copy()
    az = A2 @ first.z  # keep it feasible: the rows' bounds around the first optimum
    eq = rl == ru
    rl2[eq] = ru2[eq] = az[eq]
    rl2[~eq] = np.minimum(rl[~eq], az[~eq] - 0.1)
    ru2[~eq] = np.maximum(ru[~eq], az[~eq] + 0.1)
    again = solver.solve(c, A2, rl2, ru2, lo, hi, block)
    assert solver._st is st
    alone = B.solve_banded_lp(c, A2, rl2, ru2, lo, hi, block)
    assert float(c @ again.z) == pytest.approx(float(c @ alone.z), rel=1e-9)
    ref, _ = highs(c, A2, rl2, ru2, lo, hi)
    assert float(c @ again.z) == pytest.approx(ref, rel=0, abs=1e-8 * (1 + abs(ref)))
    hi3 = hi.copy()
    hi3[np.flatnonzero(np.isinf(hi))[0]] = 1e3
    solver.solve(c, A, rl, ru, lo, hi3, block)
    assert solver._st is not st


def test_newton_matrix_is_the_dense_kkt_matrix_in_band_order():
    """``[GᵀDG + ρI, Eᵀ; E, −ρI]`` assembled densely from the scaled LP's own ``G``,
    ``E`` at the solver's places, against the band the solver factors, entry by entry:
    every entry of the dense matrix lies inside the band, and the band holds nothing
    else (a planted wrong mirror index, a dropped pair or a misplaced multiplier fails)."""
    c, A, rl, ru, lo, hi, block = random_lp(3, nb=12)
    A = sp.csr_matrix(A)
    key = B._key(A, rl, ru, lo, hi, block)
    st = B._Structure(key)
    lp = B._scaled(st, c, A, rl, ru, lo, hi)
    d = np.random.default_rng(0).uniform(0.1, 10.0, lp.G.shape[0])
    G, E = lp.G.toarray(), lp.E.toarray()
    K = np.zeros((st.n, st.n))
    K[np.ix_(st.pz, st.pz)] = G.T @ (d[:, None] * G) + B.RHO * np.eye(st.nk)
    K[np.ix_(st.pl, st.pz)] = E
    K[np.ix_(st.pz, st.pl)] = E.T
    K[st.pl, st.pl] = -B.RHO
    ab = B.newton_band(st, lp, d)
    bw = st.bw
    i, j = np.indices(K.shape)
    inside = np.abs(i - j) <= bw
    assert np.abs(K[~inside]).max(initial=0.0) == 0.0
    dense = np.zeros_like(K)
    dense[inside] = ab[2 * bw + i[inside] - j[inside], j[inside]]
    np.testing.assert_allclose(dense, K, rtol=1e-12, atol=1e-12 * np.abs(K).max())
    # and the band is narrow: rows read two blocks of 3 columns, plus the multipliers
    assert bw <= 2 * 3 + 3


def test_an_infeasible_lp_is_not_reported_optimal():
    """Two rows that cannot both hold (x₀ + x₁ ≥ 2, x₀ + x₁ ≤ 1): no ``z``, and a status
    that says why."""
    A = sp.csr_matrix(np.array([[1.0, 1.0], [1.0, 1.0]]))
    res = B.solve_banded_lp(
        np.array([1.0, 1.0]), A, np.array([2.0, -np.inf]), np.array([np.inf, 1.0]),
        np.zeros(2), np.full(2, 5.0), np.array([0, 0]),
    )
    assert res.status != "optimal"
    assert res.z is None


def test_an_empty_row_that_cannot_hold_is_infeasible_and_one_that_can_is_ignored():
    """A row reading only a fixed column: ``0.5 ≤ x₀ = 0.2`` is infeasible (without any
    iteration), ``x₀ = 0.2 ≤ 0.5`` leaves the LP ``min x₁, x₁ ≥ −1`` (by hand: −1)."""
    A = sp.csr_matrix(np.array([[1.0, 0.0], [0.0, 1.0]]))
    lo, hi = np.array([0.2, -3.0]), np.array([0.2, 3.0])
    block, c = np.array([0, 0]), np.array([0.0, 1.0])
    bad = B.solve_banded_lp(c, A, np.array([0.5, -1.0]), np.array([np.inf, np.inf]), lo, hi, block)
    assert bad.status == "infeasible" and bad.iterations == 0
    ok = B.solve_banded_lp(c, A, np.array([-np.inf, -1.0]), np.array([0.5, np.inf]), lo, hi, block)
    assert ok.status == "optimal"
    assert ok.z == pytest.approx([0.2, -1.0], abs=1e-9)


def test_a_row_reading_far_apart_blocks_is_refused_before_any_band_is_built():
    """One row reading the first and the last block of 200 makes the half-bandwidth
    about 600: refused as ``too_wide`` (the caller's other solver takes it), with no
    iteration and no band allocated."""
    c, A, rl, ru, lo, hi, block = random_lp(5, nb=200)
    first = np.flatnonzero(block == 0)[0]
    last = np.flatnonzero(block == 199)[0]
    wide = sp.csr_matrix(([1.0, 1.0], ([0, 0], [first, last])), shape=(1, A.shape[1]))
    A2 = sp.vstack([A, wide]).tocsr()
    res = B.solve_banded_lp(c, A2, np.append(rl, -np.inf), np.append(ru, 1e9), lo, hi, block)
    assert res.status == "too_wide" and res.z is None and res.iterations == 0
    assert B.solve_banded_lp(c, A, rl, ru, lo, hi, block).status == "optimal"
