"""The compiled kernels (colift._passes) against the pure-Python ones.

Both are kept: the compiled TOPP-RA passes and admissible-speed interval are the default
wherever ``pip install`` could build them, the Python code is the fallback. They do the
same arithmetic in the same order, so the results must be bitwise equal, infeasible ones
(where and why) included. The compiled kernels are checked against toppra, cvxpy and
scipy's LPs by every other test of the suite; the Python ones against toppra here.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import toppra_time

from colift import plan
from colift.native import COMPILED
from colift.problem.boxes import torque_box
from colift.problem.problem import build_problem
from colift.topp.interval import x_interval
from colift.topp.reachability import reachability
from colift.topp.rows import Rows, fix_eta, with_rows_ahead
from colift.topp.stages import RowsStages

needs_c = pytest.mark.skipif(not COMPILED, reason="colift._passes was not built")

FIELDS = ("x", "u", "K_lo", "K_hi", "xmin", "xmax", "capped")


def _same(a, b) -> None:
    assert (a.status, a.message, a.s_fail) == (b.status, b.message, b.s_fail)
    for f in FIELDS:
        assert np.array_equal(getattr(a, f), getattr(b, f), equal_nan=True), f


def test_the_compiled_passes_were_built():
    """A normal install (pip with a C compiler, as on CI) builds colift._passes; a
    packaging mistake (setup.py dropped, the extension renamed) would silently fall back
    to the 10x slower Python loops. Set COLIFT_ALLOW_PURE_PYTHON=1 where there is no
    compiler on purpose."""
    if os.environ.get("COLIFT_ALLOW_PURE_PYTHON") == "1":
        pytest.skip("pure-Python install allowed")
    assert COMPILED


def random_rows(seed: int, N: int, m: int) -> tuple[Rows, np.ndarray]:
    """Torque-box-like rows ``±(a u + b x + c) ≤ τ`` on a random non-uniform grid, with
    a few planted special rows: zero inertia (``gu = 0``) and lines whose stage
    coefficient ``lq + 1/(2Δ)`` is exactly zero."""
    rng = np.random.default_rng(seed)
    s = np.concatenate([[0.0], np.sort(rng.uniform(0, 1, N - 2)), [1.0]])
    s = np.unique(s)
    N = s.size
    a = rng.normal(size=(N, m)) * rng.uniform(0.2, 2.0)
    b = rng.normal(size=(N, m)) * 0.3
    tau = rng.uniform(5.0, 20.0, m)
    c = rng.uniform(-0.5, 0.5, (N, m)) * tau
    gu = np.concatenate([a, -a], axis=1)
    gx = np.concatenate([b, -b], axis=1)
    g0 = np.concatenate([c - tau, -c - tau], axis=1)
    k = rng.integers(0, N, 3)
    gu[k, 0] = 0.0  # zero-inertia rows at three points
    # u ≥ 5 − x/(2Δ_i) at one stage i: lq + 1/(2Δ_i) = 0; next to the rest end
    # (K_{i+1} = {0}) it makes that stage uncontrollable
    i = N - 2 if seed % 4 == 0 else int(rng.integers(0, N - 1))
    h2 = 1.0 / (2.0 * (s[i + 1] - s[i]))
    extra = Rows(gu=np.zeros((N, 1)), gx=np.zeros((N, 1)), g0=-np.ones((N, 1)))
    extra.gu[i, 0], extra.gx[i, 0], extra.g0[i, 0] = -1.0, -h2, 5.0
    return Rows.stack(Rows(gu=gu, gx=gx, g0=g0), extra), s


@needs_c
@given(
    seed=st.integers(0, 100_000),
    m=st.integers(1, 12),
    ahead=st.booleans(),
    speeds=st.sampled_from([(0.0, 0.0), (0.3, 0.0), (0.0, 0.2), (4.0, 0.0)]),
)
@settings(max_examples=60, deadline=None)
def test_compiled_and_python_passes_are_bitwise_equal(seed, m, ahead, speeds):
    rows, s = random_rows(seed, 60, m)
    x0, x1 = speeds
    kw = dict(x_start=x0, x_end=x1, x_cap=1e4, ahead=ahead)
    _same(reachability(rows, s, backend="c", **kw), reachability(rows, s, backend="python", **kw))


@needs_c
@pytest.mark.parametrize("strategy", ["none", "optimal"])
@pytest.mark.parametrize("name", ["paper", "trio", "stretch"])
def test_embedded_scenarios_plan_the_same_with_either_backend(name, strategy, monkeypatch):
    """The whole plan (grid refinement included) is the same with the Python passes."""
    import colift.native as native

    sc = __import__("colift").load_scenario(name).with_grid(201)
    ref = plan(sc, strategy)
    monkeypatch.setattr(native, "PASSES", False)
    monkeypatch.setattr(native, "CHAIN", False)
    py = plan(sc, strategy)
    assert py.status == ref.status
    assert np.array_equal(py.s, ref.s)
    assert np.array_equal(py.sdot, ref.sdot)
    assert py.traversal_time == ref.traversal_time


@needs_c
def test_controllability_lost_is_reported_at_the_same_stage(paper):
    """A shoulder too weak for the ζ = 0 split: both backends stop at the same stage."""
    sc = paper.with_grid(201)
    pb = build_problem(sc)
    lim = list(sc.robots[1].torque_limits)
    lim[0] = 0.95 * float(np.abs(pb.c[:, pb.index.joints(1)][:, 0]).max())
    weak = dataclasses.replace(sc.robots[1], torque_limits=tuple(lim))
    pb = build_problem(dataclasses.replace(sc, robots=(sc.robots[0], weak)))
    rows = fix_eta(torque_box(pb), None)
    c = reachability(rows, pb.s, backend="c")
    _same(c, reachability(rows, pb.s, backend="python"))
    assert c.status == "infeasible" and "controllability lost" in c.message


def test_python_passes_match_toppra(paper_problem):
    """The fallback on its own against the oracle (the default backend is compared with
    toppra throughout test_plan_none.py)."""
    pb = paper_problem
    rows = fix_eta(torque_box(pb), None)
    prof = reachability(rows, pb.s, backend="python")
    from colift.topp.profile import traversal_times

    T = float(traversal_times(pb.s, prof.x)[-1])
    assert T == pytest.approx(toppra_time(rows, pb.s), rel=1e-6)


@needs_c
def test_interpolation_rows_agree(paper_problem):
    pb = paper_problem
    rows = with_rows_ahead(fix_eta(torque_box(pb), None), np.diff(pb.s))
    iv = x_interval(rows, 1e4)
    _same(
        reachability(rows, pb.s, interval=iv, backend="c"),
        reachability(rows, pb.s, interval=iv, backend="python"),
    )


def test_unknown_backend_is_refused(paper_problem):
    rows = fix_eta(torque_box(paper_problem), None)
    with pytest.raises(ValueError, match="backend must be 'c' or 'python'; got 'fortran'"):
        reachability(rows, paper_problem.s, backend="fortran")  # type: ignore[arg-type]


@needs_c
@given(seed=st.integers(0, 100_000), m=st.integers(1, 12), lower=st.booleans())
@settings(max_examples=60, deadline=None)
def test_compiled_and_python_intervals_are_bitwise_equal(seed, m, lower):
    rows, _ = random_rows(seed, 40, m)
    rng = np.random.default_rng(seed)
    # zero-inertia rows that bound x from below, from above, and one that nothing meets
    N = rows.gu.shape[0]
    z = Rows(gu=np.zeros((N, 3)), gx=np.zeros((N, 3)), g0=np.full((N, 3), -1.0))
    i, j, k = rng.integers(0, N, 3)
    z.gx[i, 0], z.g0[i, 0] = -1.0, rng.uniform(0.0, 3.0)  # x ≥ g0
    z.gx[j, 1], z.g0[j, 1] = 1.0, -rng.uniform(0.0, 3.0)  # x ≤ −g0
    z.g0[k, 2] = 1.0  # 1 ≤ 0: empty
    both = Rows.stack(rows, z)
    c = x_interval(both, 1e4, lower=lower, backend="c")
    py = x_interval(both, 1e4, lower=lower, backend="python")
    assert np.array_equal(c[0], py[0]) and np.array_equal(c[1], py[1])
    assert c[0][k] == np.inf and c[1][k] == 0.0  # empty where nothing is admissible


def test_compiled_interval_against_an_lp(paper_problem):
    """The exact MVC of the paper's rows against scipy's LP (max x over (u, x))."""
    from scipy.optimize import linprog

    rows = fix_eta(torque_box(paper_problem), None)
    lo, hi = x_interval(rows, 1e4)
    for i in range(0, paper_problem.N, 97):
        A = np.column_stack([rows.gu[i], rows.gx[i]])
        r = linprog([0.0, -1.0], A_ub=A, b_ub=-rows.g0[i], bounds=[(None, None), (0, 1e4)])
        assert r.status == 0
        assert hi[i] == pytest.approx(r.x[1], rel=1e-9)
        assert lo[i] == 0.0  # at rest the paper's cell holds its panel


@needs_c
def test_stage_solver_interval_same_either_way(paper_problem):
    rows = fix_eta(torque_box(paper_problem), None)
    st_ = RowsStages(rows, grid=paper_problem.s)
    a = st_.interval(1e4)
    b = x_interval(st_._rows, 1e4, backend="python")
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@needs_c
def test_the_compiled_passes_run_in_threads(paper_problem):
    """The kernels release the GIL (for sweeps in threads): four threads at once give
    each the profile of a plain call."""
    from concurrent.futures import ThreadPoolExecutor

    rows = fix_eta(torque_box(paper_problem), None)
    ref = reachability(rows, paper_problem.s)
    with ThreadPoolExecutor(4) as pool:
        outs = list(pool.map(lambda _: reachability(rows, paper_problem.s), range(8)))
    for out in outs:
        _same(out, ref)


# ------------------------------------------------ input checks at the public entries


def test_float32_and_integer_rows_plan_as_float64(paper_problem):
    """Both backends see float64: float32 rows give each the float64 rows' profile
    (converted once at the entry), not a float32 computation of their own."""
    rows = fix_eta(torque_box(paper_problem), None)
    r32 = Rows(*(a.astype(np.float32) for a in (rows.gu, rows.gx, rows.g0)))
    r64 = Rows(*(a.astype(np.float32).astype(np.float64) for a in (rows.gu, rows.gx, rows.g0)))
    s = paper_problem.s
    for backend in ("python",) + (("c",) if COMPILED else ()):
        _same(reachability(r32, s, backend=backend), reachability(r64, s, backend=backend))
        a, b = x_interval(r32, 1e4, backend=backend), x_interval(r64, 1e4, backend=backend)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda r, s: (Rows(r.gu, r.gx, np.where(np.arange(r.m) == 2, np.nan, r.g0)), s, {}),
         r"rows.g0 is NaN at point 0, row 2"),
        (lambda r, s: (Rows(r.gu + 0j, r.gx, r.g0), s, {}), r"rows.gu must be real numbers"),
        (lambda r, s: (Rows(r.gu[:, :3], r.gx, r.g0), s, {}), r"must have one shape"),
        (lambda r, s: (r, s[:-1], {}), r"s must have one point per point of the rows"),
        (lambda r, s: (r, s[::-1].copy(), {}), r"s must be strictly increasing"),
        (lambda r, s: (r, s, {"x_cap": np.inf}), r"x_cap must be a finite number > 0; got inf"),
        (lambda r, s: (r, s, {"x_cap": np.nan}), r"x_cap must be a finite number > 0; got nan"),
        (lambda r, s: (r, s, {"x_start": -1.0}), r"x_start \(ṡ²\) must be a finite number ≥ 0"),
        (lambda r, s: (r, s, {"x_end": None}), r"x_end \(ṡ²\) must be a finite number ≥ 0"),
        (lambda r, s: (r, s, {"x_cap": "4"}), r"x_cap must be a finite number > 0; got '4'"),
        (lambda r, s: (r, np.where(s == s[-1], np.inf, s), {}), r"s must be finite; got inf"),
    ],
    ids=["nan", "complex", "shapes", "grid-length", "grid-order", "cap-inf", "cap-nan", "x0",
         "x1-none", "cap-str", "grid-inf"],
)  # fmt: skip
def test_bad_rows_grids_and_caps_are_refused(paper_problem, change, match):
    """Refused with one message naming the field, by either backend: before, an infinite
    cap made the Python passes drop binding lines (a profile over its limits), NaN rows
    and complex rows gave each backend its own answer."""
    rows = fix_eta(torque_box(paper_problem), None)
    r, s, kw = change(rows, paper_problem.s)
    for backend in ("python",) + (("c",) if COMPILED else ()):
        with pytest.raises(ValueError, match=match):
            reachability(r, s, backend=backend, **kw)


def test_x_interval_refuses_a_bad_cap(paper_problem):
    rows = fix_eta(torque_box(paper_problem), None)
    with pytest.raises(ValueError, match=r"x_interval: x_cap must be a finite number > 0"):
        x_interval(rows, np.nan)


def test_python_reachability_uses_the_python_interval(paper_problem, monkeypatch):
    """``backend="python"`` runs no compiled code at all (the comparison tests above
    would otherwise compare the compiled interval with itself)."""
    import colift.native as native

    def boom():
        raise AssertionError("compiled kernel called")

    monkeypatch.setattr(native, "kernels", boom)
    rows = fix_eta(torque_box(paper_problem), None)
    assert reachability(rows, paper_problem.s, backend="python").status == "ok"


@needs_c
def test_kernels_refuse_sizes_that_overflow():
    """N·m computed in C must not wrap around (it would let tiny buffers through)."""
    from colift import _passes

    a = np.zeros(1)
    with pytest.raises(ValueError, match="bad sizes"):
        _passes.interval(2**61 + 1, 4, a, a, a, 1e-10, 1.0, True, 10, a, a)
    with pytest.raises(ValueError, match="must be 4 contiguous float64"):
        _passes.interval(1, 4, a, a, a, 1e-10, 1.0, True, 10, a, a)


# ------------------------------------------------ the compiled chain kinematics (colift._chain)


def _ur5_pair_seeds(M: int = 400):
    """ur5-pair's left arm, its grid joint path (201 points), and M points between the
    nodes with their Hermite seeds and tool targets."""
    from colift.core.path import attached, sample_pose
    from colift.robots.spatial.chain import _chain, hermite_seeds

    sc = __import__("colift").load_scenario("ur5-pair").with_grid(201)
    pb = build_problem(sc)
    rob, jp = sc.robots[0], pb.joints[0]
    arm = rob.arm(sc.gravity)
    s = np.sort(np.random.default_rng(5).uniform(0, 1, M))
    seeds, _ = hermite_seeds(pb.s, jp.q, jp.dq, jp.ddq, s)
    g = rob.spec.grasp
    tool = attached(sample_pose(sc.path, s), g.translation, g.rotation)
    return arm, _chain(arm), tool, seeds


@needs_c
@pytest.mark.parametrize("offset", ["none", "mixed", "far"])
def test_compiled_chain_equals_numpy(offset):
    """The compiled seed test decides convergence at the same points as the numpy one
    and gives the same J, q′, q″ to round-off (Pinocchio is the oracle of both:
    test_spatial_ik.py). "mixed": seeds off by 1e-13 … 1e-9 rad, around the residual
    bound 1e-10, some converged and some not."""
    from colift.robots.spatial.chain import _seeded_batch

    arm, chain, tool, seeds = _ur5_pair_seeds()
    rng = np.random.default_rng(6)
    size = {"none": 0.0, "mixed": 10.0 ** rng.uniform(-13, -9, (len(seeds), 1)), "far": 1e-6}
    seeds = seeds + size[offset] * rng.normal(size=seeds.shape)
    c = _seeded_batch(arm, chain, tool, seeds, backend="c")
    py = _seeded_batch(arm, chain, tool, seeds, backend="python")
    assert c is not None and py is not None
    assert np.array_equal(c[0], py[0])
    assert c[0].all() == (offset == "none") and c[0].any() == (offset != "far")
    assert c[5] and not py[5]  # the kernel cleared every J of the singularity test
    for a, b in zip(c[1:5], py[1:5], strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


@needs_c
def test_compiled_joint_path_equals_numpy():
    """The whole seeded joint path (Newton steps for the seeds that need them, the
    singularity and joint-limit tests) is the same with either backend."""
    from colift.robots.spatial.ik import joint_path_spatial

    arm, _, tool, seeds = _ur5_pair_seeds()
    seeds[::40] += 1e-7  # these go through the Pinocchio loop
    c = joint_path_spatial(arm, tool, seeds=seeds, backend="c")
    py = joint_path_spatial(arm, tool, seeds=seeds, backend="python")
    assert np.array_equal(c.iterations, py.iterations) and c.iterations[::40].min() >= 1
    for f in ("q", "dq", "ddq", "J"):
        np.testing.assert_allclose(getattr(c, f), getattr(py, f), rtol=1e-12, atol=1e-12)


@needs_c
def test_compiled_chain_reports_an_exactly_singular_jacobian():
    """A chain of five joints has a zero column in J: at converged points the LU finds a
    zero pivot, and the batch hands the points to the loop (None), as numpy's solve."""
    from colift.core.path import PoseSamples
    from colift.robots.spatial.chain import _batch_kinematics, _seeded_batch

    arm, chain, tool, seeds = _ur5_pair_seeds(20)
    _, R6, p6 = chain.frame
    five = dataclasses.replace(chain, joints=chain.joints[:5], frame=(chain.joints[4][0], R6, p6))
    R, p, _, _ = _batch_kinematics(five, seeds)  # the poses the five joints reach
    exact = PoseSamples(tool.s, p, tool.dp, tool.ddp, R, tool.w1, tool.w2)
    assert _seeded_batch(arm, five, exact, seeds, backend="python") is None
    assert _seeded_batch(arm, five, exact, seeds, backend="c") is None


@needs_c
def test_compiled_gram_finds_the_first_small_singular_value():
    """gram(J, t²) returns the first point with σ_min(J) ≤ t (from numpy's SVD), or -1."""
    from colift import _chain

    rng = np.random.default_rng(7)
    t = 1e-3
    J = np.empty((50, 6, 6))
    smin = rng.uniform(0.5, 2.0, 50) * t
    smin[rng.uniform(size=50) < 0.7] = 1.5 * t  # most well above t
    for k in range(50):
        U, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        V, _ = np.linalg.qr(rng.normal(size=(6, 6)))
        J[k] = U @ np.diag([2.0, 1.5, 1.0, 0.7, 0.3, smin[k]]) @ V.T
    svd = np.linalg.svd(J, compute_uv=False)[:, -1]
    first = np.flatnonzero(svd <= t)
    assert first.size and first[0] > 0
    assert _chain.gram(50, J, t * t) == first[0]
    assert _chain.gram(first[0], J[: first[0]].copy(), t * t) == -1


@needs_c
def test_compiled_chain_refuses_bad_input():
    from colift import _chain

    _, chain, _, _ = _ur5_pair_seeds(4)
    table = chain.table.copy()
    M = 3
    a6, a9, a3, a1, a36 = (np.zeros(M * n) for n in (6, 9, 3, 1, 36))
    ok = (chain.frame_row, a6, a9, a3, a6, a6, 1e-20, 2.9, 1e-6, a1, a36, a6.copy(), a6.copy())
    _chain.seeded(M, 6, table, *ok)  # well-formed
    bad = table.copy()
    bad[2, 12] = 3.0
    with pytest.raises(ValueError, match="joint 2 has axis 3 and index"):
        _chain.seeded(M, 6, bad, *ok)
    bad = table.copy()
    bad[1, 13] = 6.0
    with pytest.raises(ValueError, match="joint 1 has axis"):
        _chain.seeded(M, 6, bad, *ok)
    with pytest.raises(ValueError, match="n = 7 joints"):
        _chain.seeded(M, 7, table, *ok)
    with pytest.raises(ValueError, match="q must be 18 contiguous float64"):
        _chain.seeded(M, 6, table, chain.frame_row, a6[:-1], *ok[2:])
    with pytest.raises(ValueError, match="bad sizes"):
        _chain.gram(2**60, a36, 1.0)


@needs_c
def test_the_compiled_chain_runs_in_threads():
    from concurrent.futures import ThreadPoolExecutor

    from colift.robots.spatial.chain import _seeded_batch

    arm, chain, tool, seeds = _ur5_pair_seeds()
    ref = _seeded_batch(arm, chain, tool, seeds, backend="c")
    with ThreadPoolExecutor(4) as pool:
        outs = list(
            pool.map(lambda _: _seeded_batch(arm, chain, tool, seeds, backend="c"), range(8))
        )
    for out in outs:
        for a, b in zip(out, ref, strict=True):
            assert np.array_equal(a, b)


def test_python_joint_path_uses_no_compiled_chain(monkeypatch):
    """``backend="python"`` runs no compiled chain code (the comparisons above would
    otherwise compare the compiled kernel with itself)."""
    import colift.native as native
    from colift.robots.spatial.ik import joint_path_spatial

    def boom():
        raise AssertionError("compiled kernel called")

    arm, _, tool, seeds = _ur5_pair_seeds(50)
    monkeypatch.setattr(native, "chain_kernels", boom)
    assert joint_path_spatial(arm, tool, seeds=seeds, backend="python").q.shape == (50, 6)


def test_one_module_missing_leaves_the_other_compiled(monkeypatch):
    """The two extensions are optional each: without colift._chain the TOPP-RA passes
    still run compiled, and the reverse."""
    import colift.native as native

    monkeypatch.setattr(native, "CHAIN", False)
    monkeypatch.setattr(native, "PASSES", True)
    assert native.backend(None, "x", "passes") == "c"
    assert native.backend(None, "x", "chain") == "python"
    with pytest.raises(ValueError, match=r"backend 'c' \(colift._chain\) was not built"):
        native.backend("c", "x", "chain")
    monkeypatch.setattr(native, "CHAIN", True)
    monkeypatch.setattr(native, "PASSES", False)
    assert native.backend(None, "x", "passes") == "python"
    assert native.backend(None, "x", "chain") == "c"


# ------------------------------------- the s̈ bounds and the payloads' envelope (colift._passes)


def _bounds_rows(seed: int, N: int, m: int):
    """Random rows with every kind the bounds tell apart: u-rows of both signs, rows
    without u that hold, that fail by less than their tolerance and by more, exact
    zeros of the numerator, and non-finite coefficients."""
    rows, _ = random_rows(seed, N, m)
    gu, gx, g0 = (a.copy() for a in (rows.gu, rows.gx, rows.g0))
    rng = np.random.default_rng(seed)
    i, j = rng.integers(1, N, 2)
    gu[i, 0], gx[i, 0], g0[i, 0] = 0.0, 0.0, 0.5e-9  # fails by less than 1e-9 (1 + |g0|)
    gu[j, -1], gx[j, -1], g0[j, -1] = 0.0, 1.0, 3.0  # no u, and x·1 + 3 ≤ 0 never holds
    k = rng.integers(0, N)
    gx[k, 1], g0[k, 1] = 0.0, 0.0  # rhs 0: a bound of ±0
    if seed % 3 == 0:
        gx[rng.integers(0, N), 2] = np.inf  # inf · x, NaN at x = 0
    return gu, gx, g0


@needs_c
@given(seed=st.integers(0, 100_000), m=st.integers(1, 10))
@settings(max_examples=60, deadline=None)
def test_compiled_and_numpy_sddot_bounds_are_equal(seed, m):
    """The compiled s̈ bounds are numpy's (the same values, NaN where numpy's are, the
    empty ranges), up to the sign of a zero bound."""
    from colift.topp.rows import sddot_bounds_at

    gu, gx, g0 = _bounds_rows(seed, 30, m)
    rng = np.random.default_rng(seed)
    xs = [rng.uniform(0.0, 50.0, 30), np.zeros(30), np.full(30, 1e3)]
    with np.errstate(invalid="ignore"):  # (inf · 0 in numpy's)
        py_all = sddot_bounds_at(gu, gx, g0, xs, "python")
    for c, py in zip(sddot_bounds_at(gu, gx, g0, xs, "c"), py_all, strict=True):
        assert np.array_equal(c, py, equal_nan=True)
        assert np.isinf(c[..., 0]).sum() >= 1  # the row that never holds empties its point


@needs_c
@pytest.mark.parametrize("backend", ["c", "python"])
def test_a_row_without_sddot_is_held_within_its_tolerance(backend):
    """``x − 2 ≤ 0`` at ``x = 2 + 2.5e-9`` holds within ``1e-9 (1 + |g0|) = 3e-9``
    (without the ``| |``: −1e-9, and the range would be empty); at ``2 + 4e-9`` not."""
    from colift.topp.rows import sddot_bounds

    gu, gx, g0 = (
        np.array([[1.0, -1.0, 0.0]]),
        np.array([[0.0, 0.0, 1.0]]),
        np.array([[-1.0, -1.0, -2.0]]),
    )
    held = sddot_bounds(gu, gx, g0, np.array([2.0 + 2.5e-9]), backend)[0]
    assert held.tolist() == [-1.0, 1.0]
    empty = sddot_bounds(gu, gx, g0, np.array([2.0 + 4e-9]), backend)[0]
    assert empty.tolist() == [np.inf, -np.inf]


def _envelope_by_hand(coef, n, u, x, largest: bool):
    """Every member's ``a u + b x + c`` (P, g, t), the extreme one per group and the
    first member that attains it."""
    a = coef[:, :, :, n]  # (P, 3, g, t)
    v = a[:, 0] * u + a[:, 1] * x + a[:, 2]
    pick = np.argmax if largest else np.argmin
    return (v.max(axis=0) if largest else v.min(axis=0)), pick(v, axis=0)


@needs_c
@pytest.mark.parametrize("largest", [True, False])
def test_compiled_and_numpy_envelopes_are_equal_and_by_hand(largest):
    """The payloads' envelope of each group at points of the stages (some asked
    twice, some not at all): compiled and numpy bitwise equal; both the extreme member
    by hand, ties (repeated members, as a padded group has) to the first."""
    from colift.topp.envelope import _envelope

    rng = np.random.default_rng(7)
    P, g, N = 5, 4, 30
    coef = rng.normal(size=(P, 3, g, N))
    coef[3] = coef[1]  # member 3 repeats member 1: a tie wherever 1 is the extreme
    n = np.concatenate([rng.integers(0, N, 50), [0, N - 1, 0]])
    u, x = rng.normal(size=n.size), rng.uniform(0.0, 5.0, n.size)
    beats = np.greater if largest else np.less
    c = _envelope(coef, n, u, x, beats, "c")
    py = _envelope(coef, n, u, x, beats, "python")
    assert np.array_equal(c[0], py[0]) and np.array_equal(c[1], py[1])
    value, which = _envelope_by_hand(coef, n, u, x, largest)
    np.testing.assert_allclose(c[0], value, rtol=1e-14, atol=1e-14)
    assert np.array_equal(c[1], which) and not (c[1] == 3).any() and (c[1] == 1).any()


@needs_c
def test_the_new_kernels_refuse_bad_input():
    from colift import _passes

    a, out = np.zeros(4), np.zeros(2)
    with pytest.raises(ValueError, match="x must be 1 contiguous float64"):
        _passes.bounds_at(1, 4, a, a, a, a, out)
    coef = np.zeros((2, 3, 1, 4))
    n = np.array([0, 4])  # stage 4 of 0..3
    o, w = np.zeros((1, 2)), np.zeros((1, 2), dtype=np.int64)
    with pytest.raises(ValueError, match=r"n\[1\] is not a stage of 0..3"):
        _passes.envelope(2, 1, 4, 2, coef, n, np.zeros(2), np.zeros(2), True, o, w)
    with pytest.raises(ValueError, match="n must be 2 contiguous int64"):
        _passes.envelope(2, 1, 4, 2, coef, n.astype(float), np.zeros(2), np.zeros(2), True, o, w)
    with pytest.raises(ValueError, match="which must be 2 contiguous int64"):
        _passes.envelope(2, 1, 4, 2, coef, n, np.zeros(2), np.zeros(2), True, o, o)


@needs_c
def test_compiled_and_numpy_cut_rows_are_equal():
    """The rows of chosen exact conditions (facets and each group's own ``L − H``) of a
    payload set's stages: compiled and numpy to the bit, a facet's against its sum by
    hand; an out-of-range member is refused."""
    import tomllib
    from importlib import resources

    from colift import build_problem, scenario_from_dict
    from colift.topp.envelope import choice_rows
    from colift.topp.shared_rows import shared_rows

    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": 21}
    d["object"]["uncertainty"] = {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]}
    sh = shared_rows(torque_box(build_problem(scenario_from_dict(d))))
    N, F, g = sh.nu_pos.shape
    P = sh.lo.shape[3]
    rng = np.random.default_rng(11)
    t = 300
    st, c = rng.integers(0, N, t), rng.integers(0, F + g, t)
    pl, ph = rng.integers(0, P, (t, g)), rng.integers(0, P, (t, g))
    assert (c >= F).any() and (c < F).any()
    got = choice_rows(sh, (st, c, pl, ph), "c")
    assert np.array_equal(got, choice_rows(sh, (st, c, pl, ph), "python"))
    i = int(np.flatnonzero(c < F)[0])
    lo = [sh.lo[:, st[i], j, pl[i, j]] for j in range(g)]  # (3,) each
    hi = [sh.hi[:, st[i], j, ph[i, j]] for j in range(g)]
    want = sum(
        sh.nu_pos[st[i], c[i], j] * lo[j] + sh.nu_neg[st[i], c[i], j] * hi[j] for j in range(g)
    )
    np.testing.assert_allclose(got[i], want, rtol=1e-12, atol=1e-12)
    j = int(np.flatnonzero(c >= F)[0])
    k = c[j] - F
    assert np.array_equal(got[j], sh.lo[:, st[j], k, pl[j, k]] - sh.hi[:, st[j], k, ph[j, k]])
    pl[5, 0] = P
    with pytest.raises(ValueError, match="condition 5 names"):
        choice_rows(sh, (st, c, pl, ph), "c")


@needs_c
def test_compiled_exact_conditions_are_numpys():
    """The exact conditions of a payload set compiled a point at a time: numpy's
    envelopes' spreads ``L − H``, members and scales to the bit, the facets (summed in
    another order than numpy's product) to round-off; a stage out of range refused."""
    import tomllib
    from importlib import resources

    from colift import build_problem, scenario_from_dict
    from colift.topp.envelope import exact_conditions
    from colift.topp.shared_rows import shared_rows

    d = tomllib.loads(resources.files("colift.scenarios").joinpath("paper.toml").read_text())
    d["grid"] = {"points": 21}
    d["object"]["uncertainty"] = {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]}
    sh = shared_rows(torque_box(build_problem(scenario_from_dict(d))))
    F = sh.nu_both.shape[1]
    rng = np.random.default_rng(4)
    n = np.concatenate([np.arange(21), rng.integers(0, 21, 40)])
    u, x = rng.uniform(-40.0, 40.0, n.size), rng.uniform(0.0, 60.0, n.size)
    vc, sc_, chc = exact_conditions(sh, n, u, x, "c")
    vp, sp, chp = exact_conditions(sh, n, u, x, "python")
    assert np.array_equal(vc[:, F:], vp[:, F:]) and np.array_equal(sc_, sp)
    np.testing.assert_allclose(vc[:, :F], vp[:, :F], rtol=0, atol=1e-13 * sp.max())
    i, c = np.nonzero(vp > 0)
    assert i.size > 20
    for a, b in zip(chc(i, c), chp(i, c), strict=True):
        assert np.array_equal(a, b)
    with pytest.raises(ValueError, match=r"n\[3\] is not a stage of 0..20"):
        exact_conditions(sh, np.array([0, 1, 2, 21]), u[:4], x[:4], "c")
