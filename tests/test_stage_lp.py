"""The two stage solvers of strategy ``optimal`` (issue 10 §3).

``optimal_method = "eliminate"`` (zonotope facets) and ``"lp"`` (η as variables of
every stage LP) must give the same collocation optimum; each is also checked against
an independent oracle (scipy's HiGHS per point for the MVC, cvxpy + Clarabel with η
free for the traversal time), and a planted bug must be caught.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import rng_scenario_dict
from oracles import mvc_lp, verscheure_time

from colift import ColiftError, load_scenario, plan, scenario_from_dict
from colift.errors import ScenarioError, StrategyError
from colift.problem.boxes import limit_boxes, torque_box
from colift.problem.problem import build_problem
from colift.topp.eliminate import eliminate_eta
from colift.topp.interval import x_interval
from colift.topp.profile import traversal_times
from colift.topp.rows import BoxRows
from colift.topp.stage_lp import LpStages
from colift.topp.stages import RowsStages, choose_method, eliminated_rows

ALL_LIMITS = dict(
    internal_force=100.0, internal_moment=100.0, grasp_force=400.0, grasp_moment=200.0
)
#: the agreement issue 10 asks for (measured: about 1e-15)
AGREE = 1e-6


def _T(prof, s):
    assert prof.status == "ok", prof.message
    return float(traversal_times(s, prof.x)[-1])


def _both(sc):
    # the stage LPs have one η per stage: compare on the collocation scheme
    sc = sc.with_planner(discretization="collocation")
    el = plan(sc.with_planner(optimal_method="eliminate"), "optimal", check=False)
    lp = plan(sc.with_planner(optimal_method="lp"), "optimal", check=False)
    return el, lp


@pytest.mark.parametrize("limits", [False, True], ids=["torques", "all-limits"])
def test_paper_methods_agree(limits):
    sc = load_scenario("paper").with_grid(301)
    if limits:
        sc = sc.with_limits(**ALL_LIMITS)
    el, lp = _both(sc)
    assert el.extras["optimal_method"] == "eliminate"
    assert lp.extras["optimal_method"] == "lp"
    assert lp.traversal_time == pytest.approx(el.traversal_time, rel=AGREE)
    np.testing.assert_allclose(lp.mvc_common, el.mvc_common, rtol=1e-9, atol=1e-9)
    for a, b in zip(lp.controllable, el.controllable, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(lp.sddot_range, el.sddot_range, rtol=1e-9, atol=1e-9)
    # every limit holds along the LP plan too
    assert all(c["satisfied"] for c in lp.limit_checks.values())


def test_paper_refined_grid_agrees():
    """A refined (non-uniform) grid after the continuous-time check: both the same."""
    sc = (
        load_scenario("paper")
        .with_grid(201)
        .with_planner(refine_method="insert", discretization="collocation")
    )
    el = plan(sc.with_planner(optimal_method="eliminate"), "optimal")
    lp = plan(sc.with_planner(optimal_method="lp"), "optimal")
    assert el.continuous_check.grid_final > el.continuous_check.grid_initial
    assert lp.s.shape == el.s.shape
    assert lp.traversal_time == pytest.approx(el.traversal_time, rel=AGREE)


def test_friction_methods_agree():
    """Bounds affine in ṡ² (viscous friction, linearised): each side its own LP row."""
    sc = load_scenario("asym").with_grid(201)
    el, lp = _both(sc)
    assert lp.traversal_time == pytest.approx(el.traversal_time, rel=AGREE)


@pytest.mark.parametrize("seed", range(6))
def test_random_cells_agree(seed):
    try:
        sc = scenario_from_dict(rng_scenario_dict(seed, points=121))
        if seed % 2:
            sc = sc.with_limits(**ALL_LIMITS)
        el, lp = _both(sc)
    except ColiftError:
        pytest.skip("random cell is bad input")
    assert el.status == lp.status
    if el.ok:
        assert lp.traversal_time == pytest.approx(el.traversal_time, rel=AGREE)


def test_mvc_matches_scipy_per_point():
    sc = load_scenario("paper").with_grid(201).with_limits(**ALL_LIMITS)
    pb = build_problem(sc)
    box = BoxRows.stack(torque_box(pb), limit_boxes(pb))
    _, xmax = LpStages(box).interval(1e4)
    for i in range(0, pb.N, 20):
        ref, _ = mvc_lp(box, i)
        assert xmax[i] == pytest.approx(ref, rel=1e-7, abs=1e-9)


# ------------------------------------------------------------ synthetic boxes, any k


def synthetic_box(N: int, m: int, k: int, seed: int) -> BoxRows:
    """Smooth random rows ``|A u + Bx x + C + D η| ≤ 1``: any number of robots' worth.

    ``|C| ≤ 0.3`` keeps rest admissible with ``η = 0``; ``Bx > 0`` bounds the speed.
    """
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, N)[:, None]

    def smooth(*shape: int) -> np.ndarray:
        a, b, ph = (rng.normal(size=shape) for _ in range(3))
        return a + b * np.sin(2.0 * np.pi * s.reshape(N, *([1] * len(shape))) + ph)

    A = smooth(m)
    Bx = np.abs(smooth(m)) * 0.02 + 0.005
    C = 0.3 * np.tanh(smooth(m))
    D = smooth(m, k)
    z = np.zeros((N, m))
    labels = tuple(f"row{j}" for j in range(m))
    return BoxRows(A, Bx, C, D, z, z.copy(), z + 1.0, z.copy(), labels)


SYNTH = [(9, 6), (8, 6), (12, 6), (10, 7), (11, 9), (12, 10), (14, 12), (15, 12)]


@pytest.mark.parametrize(("m", "k"), SYNTH, ids=[f"m{m}-k{k}" for m, k in SYNTH])
def test_synthetic_any_k_agrees_with_elimination(m, k):
    """Three planar robots are k = 6 with m = 9 torque rows; k = 12 is three spatial
    robots' η (or five planar ones'). Up to this session the rank test
    (``‖ν‖ > 1e-9‖D‖^k``) dropped genuine facets of the k = 12 boxes (every one); the
    scale-free test keeps them."""
    box = synthetic_box(101, m, k, seed=m * 100 + k)
    s = np.linspace(0.0, 1.0, 101)
    el = RowsStages(eliminate_eta(box), "eliminate").reachability(s, x_cap=1e4)
    lp = LpStages(box).reachability(s, x_cap=1e4)
    assert _T(lp, s) == pytest.approx(_T(el, s), rel=AGREE)
    np.testing.assert_allclose(lp.xmax, el.xmax, rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize(("m", "k"), [(14, 12), (15, 12)])
def test_synthetic_k12_mvc_per_point(m, k):
    """k = 12 (three spatial robots): the MVC of the LPs is scipy's HiGHS per point."""
    box = synthetic_box(41, m, k, seed=m * 100 + k)
    _, xmax = LpStages(box).interval(1e4)
    for i in range(0, 41, 4):
        ref, _ = mvc_lp(box, i)
        assert xmax[i] == pytest.approx(ref, rel=1e-7, abs=1e-9)


@pytest.mark.parametrize(("m", "k"), [(9, 6), (14, 12)], ids=["three-planar", "k12"])
def test_synthetic_against_cvxpy(m, k):
    box = synthetic_box(41, m, k, seed=7 + k)
    s = np.linspace(0.0, 1.0, 41)
    T = _T(LpStages(box).reachability(s, x_cap=1e4), s)
    ref = verscheure_time(box, s, eta_free=True)
    assert ref is not None
    assert T == pytest.approx(ref, rel=5e-3)


def test_planted_bug_is_caught():
    """Dropping one η column (a robot's share fixed) must show in T and against cvxpy."""
    box = synthetic_box(41, 9, 6, seed=13)
    s = np.linspace(0.0, 1.0, 41)
    bug = dataclasses.replace(box, D=box.D[:, :, 1:])
    T_bug = _T(LpStages(bug).reachability(s, x_cap=1e4), s)
    T_el = _T(RowsStages(eliminate_eta(box)).reachability(s, x_cap=1e4), s)
    ref = verscheure_time(box, s, eta_free=True)
    assert abs(T_bug - T_el) > 100 * AGREE * T_el
    assert abs(T_bug - ref) > 5e-3 * ref


# ------------------------------------------------------------ choice and validation


def test_auto_rule():
    pb = build_problem(load_scenario("paper").with_grid(51))
    box = torque_box(pb)
    assert eliminated_rows(box) == 30
    assert choose_method(box) == "eliminate"
    full = BoxRows.stack(box, limit_boxes(build_problem(pb.scenario.with_limits(**ALL_LIMITS))))
    assert eliminated_rows(full) == 2730
    assert choose_method(full) == "lp"
    assert choose_method(full, "eliminate") == "eliminate"
    # k = 12: eliminated where the facets are few (28 here), LPs beyond AUTO_MAX_K
    assert choose_method(synthetic_box(5, 14, 12, seed=1)) == "eliminate"
    assert choose_method(synthetic_box(5, 15, 13, seed=1)) == "lp"
    with pytest.raises(ValueError, match="auto, eliminate, lp"):
        choose_method(box, "simplex")


def test_scenario_field():
    sc = load_scenario("paper")
    assert sc.planner.optimal_method == "auto"
    assert sc.with_planner(optimal_method="lp").planner.optimal_method == "lp"
    with pytest.raises(ScenarioError, match="planner.optimal_method"):
        sc.with_planner(optimal_method="fast")


def test_auto_rule_big_k():
    """4 ≤ k: elimination while ν comes from a null space of dimension m − k ≤ 4 and the
    facets are at most AUTO_MAX_ROWS_BIG_K; LPs once LAPACK minors would be needed."""
    assert eliminated_rows(synthetic_box(5, 8, 6, seed=1)) == 16
    assert choose_method(synthetic_box(5, 8, 6, seed=1)) == "eliminate"
    assert choose_method(synthetic_box(5, 9, 6, seed=1)) == "eliminate"  # 72 facets, r = 3
    assert eliminated_rows(synthetic_box(5, 10, 6, seed=1)) == 240
    assert choose_method(synthetic_box(5, 10, 6, seed=1)) == "eliminate"  # r = 4
    assert choose_method(synthetic_box(5, 11, 6, seed=1)) == "lp"  # r = 5: LAPACK minors


@pytest.mark.parametrize("m, k", [(8, 4), (9, 6), (10, 6), (12, 9)])
def test_null_space_facets_equal_the_minors(m, k):
    """ν from the left null space (k > 3, m − k ≤ 4) against the k-minors it replaces:
    the same facet rows up to the sign of each pair, the same rank test."""
    import colift.topp.eliminate as C

    box = synthetic_box(40, m, k, seed=m + k)
    fast = C.eliminate_eta(box)
    old = C.NULL_SPACE_MAX_R
    try:
        C.NULL_SPACE_MAX_R = 0  # force the k-minors
        ref = C.eliminate_eta(box)
    finally:
        C.NULL_SPACE_MAX_R = old
    assert fast.m == ref.m
    S = fast.m // 2
    a = np.stack([fast.gu, fast.gx, fast.g0], axis=2)
    b = np.stack([ref.gu, ref.gx, ref.g0], axis=2)
    swap = np.r_[S : 2 * S, 0:S]  # the pair's rows in the other order: ν's sign flipped
    err = np.minimum(np.abs(a - b).max(axis=2), np.abs(a[:, swap] - b).max(axis=2))
    assert err.max() <= 1e-9 * np.abs(b).max()


def _batched_and_scalar(sc, monkeypatch):
    fast = plan(sc, "optimal", check=False)
    with monkeypatch.context() as m:
        m.setattr(LpStages, "batch", False)
        slow = plan(sc, "optimal", check=False)
    return fast, slow


@pytest.mark.parametrize(
    "name, points", [("trio", 301), ("ur5-pair", 201), ("ur10-trio", 101), ("paper", 201)]
)
def test_batched_lps_equal_one_daqp_call_each(name, points, monkeypatch):
    """LpStages certifies known working sets at other points in batches and skips the
    backward LPs the interval LPs answer: the same MVC, profile and s̈ ranges as one
    certified daqp call per LP (LpStages.batch = False)."""
    sc = load_scenario(name).with_grid(points).with_planner(optimal_method="lp")
    fast, slow = _batched_and_scalar(sc, monkeypatch)
    assert fast.status == slow.status == "ok"
    assert fast.traversal_time == pytest.approx(slow.traversal_time, rel=1e-12)
    np.testing.assert_allclose(fast.sdot, slow.sdot, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(fast.sddot, slow.sddot, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(fast.sddot_range, slow.sddot_range, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(fast.mvc_common, slow.mvc_common, rtol=1e-9, atol=1e-12)
    for a, b in zip(fast.controllable, slow.controllable, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("seed", range(6))
def test_batched_lps_on_random_cells(seed, monkeypatch):
    try:
        sc = scenario_from_dict(rng_scenario_dict(seed, points=121))
        if seed % 2:
            sc = sc.with_limits(**ALL_LIMITS)
        sc = sc.with_planner(optimal_method="lp")
        fast, slow = _batched_and_scalar(sc, monkeypatch)
    except ColiftError:
        pytest.skip("random cell is bad input")
    assert fast.status == slow.status
    if fast.ok:
        assert fast.traversal_time == pytest.approx(slow.traversal_time, rel=1e-12)
        np.testing.assert_allclose(fast.sddot_range, slow.sddot_range, rtol=1e-8, atol=1e-9)


@pytest.mark.parametrize("name", ["paper", "trio", "ur5-pair", "asym", "paper-uncertain"])
def test_kept_rows_bound_below_dedup(name):
    """choose_method's shortcut: the probe bound never exceeds the rows dedup keeps (so
    it decides "lp" only where the full count would), with and without [limits]; with
    two probe points it is no larger than with eight (tried first: a payload set's rows
    decide there)."""
    from colift.topp.eliminate import dedup
    from colift.topp.stages import _kept_rows_lower_bound

    sc = load_scenario(name).with_grid(101)
    for s in (sc, sc.with_limits(**ALL_LIMITS)):
        pb = build_problem(s)
        box = torque_box(pb)
        lim = limit_boxes(pb)
        for b in (box, box if lim is None else BoxRows.stack(box, lim)):
            doubled = BoxRows.stack(b, b)  # every row twice: dedup keeps one of each
            for bb in (b, doubled):
                assert _kept_rows_lower_bound(bb) <= dedup(bb).D.shape[1]
                assert _kept_rows_lower_bound(bb, 2) <= _kept_rows_lower_bound(bb)
    assert _kept_rows_lower_bound(synthetic_box(5, 9, 6, seed=1)) == 9
    assert _kept_rows_lower_bound(synthetic_box(5, 9, 6, seed=1), 2) <= 9


@pytest.mark.parametrize("name", ["trio", "ur5-pair", "paper"])
def test_min_norm_batch_equals_one_qp_each(name, monkeypatch):
    """The batched min-norm η (working sets of every PROBE_STRIDE-th point certified at
    the others) is daqp's η at every point, feasible, never of a larger norm: three
    planar robots, two UR5s, paper with every limit."""
    from colift.strategies import optimal as opt_mod

    sc = load_scenario(name).with_grid(201)
    if name == "paper":
        sc = sc.with_limits(**ALL_LIMITS)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    box = opt_mod.full_box(pb, torque_box(pb))
    x = res.sdot**2
    u = np.append(res.sddot, res.sddot_end)
    fast, v_fast, fb_fast = opt_mod.min_norm_eta(box, u, x)
    monkeypatch.setattr(opt_mod, "PROBE_STRIDE", 1)
    slow, v_slow, fb_slow = opt_mod.min_norm_eta(box, u, x)
    assert fb_fast == fb_slow == 0
    scale = 1.0 + np.abs(slow).max()
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-8 * scale)
    assert v_fast < 1e-9 and v_slow < 1e-9
    assert np.all(np.linalg.norm(fast, axis=1) <= np.linalg.norm(slow, axis=1) + 1e-8 * scale)


@pytest.mark.parametrize("seed", [0, 1, 4])
def test_rank_deficient_eta_coefficients_are_not_eliminated(seed):
    """Where D has rank below k every facet vanishes: the elimination used to return no
    rows there (an MVC 300x the LP's); now it refuses. The stage LPs are right there
    too (a nearly singular completed working set once gave a "vertex" ~1e14 away and
    an MVC up to 5 % too high): max ṡ² at every point against scipy's LP."""
    import dataclasses

    from scipy.optimize import linprog

    from colift.errors import EliminationError

    box = synthetic_box(40, 9, 6, seed=seed)
    D = box.D.copy()
    D[10:30, :, -1] = D[10:30, :, 0]  # two η-coordinates act alike on a stretch
    bad = dataclasses.replace(box, D=D)
    with pytest.raises(EliminationError, match="grid point 10"):
        eliminate_eta(bad)
    got = LpStages(bad).interval(1e4)[1]
    k = bad.D.shape[2]
    for i in range(40):
        M = np.column_stack([bad.A[i], bad.Bx[i], bad.D[i]])
        A_ub = np.vstack([M, -M])
        b_ub = np.concatenate([bad.rad0[i] - bad.C[i], bad.rad0[i] + bad.C[i]])
        ref = linprog(np.r_[0.0, -1.0, np.zeros(k)], A_ub=A_ub, b_ub=b_ub,
                      bounds=[(None, None), (0, 1e4)] + [(None, None)] * k)  # fmt: skip
        assert ref.status == 0
        assert got[i] == pytest.approx(ref.x[1], rel=1e-9), i


def test_auto_takes_the_lps_where_elimination_does_not_apply():
    import dataclasses

    from colift.errors import EliminationError
    from colift.strategies.optimal import OptimalDistribution

    box = synthetic_box(30, 9, 6, seed=5)
    D = box.D.copy()
    D[7, :, -1] = D[7, :, 0]
    bad = dataclasses.replace(box, D=D)
    dist = OptimalDistribution(strategy="optimal", limits=None, extras={})
    assert choose_method(bad) == "eliminate"  # by its size
    stages, info = dist.stage_solver(bad, "auto", None)
    assert isinstance(stages, LpStages) and info["optimal_method"] == "lp"
    with pytest.raises(EliminationError, match='optimal_method = "lp"'):
        dist.stage_solver(bad, "eliminate", None)
    # interpolation needs the elimination: the advice is collocation, not "eliminate"
    with pytest.raises(StrategyError, match="use discretization = 'collocation'"):
        dist.stage_solver(bad, "auto", None, None, "interpolation", np.linspace(0, 1, 30))


@pytest.mark.parametrize(("m", "k"), [(6, 3), (9, 6), (14, 12)])
def test_elimination_is_free_of_units(m, k):
    """The same set in other units gives the same rows' MVC: η's coordinates scaled by
    1e-4 on half of them (η ↦ C⁻¹η), and each row (its coefficients, centre and radius)
    by a factor in [1e-3, 1e3]. The rank test compared ν with ‖D‖^k before, which
    dropped real facets in such units (a tiny-scale `trio` planned over its limits)."""
    import dataclasses

    box = synthetic_box(30, m, k, seed=m * k)
    ref = x_interval(eliminate_eta(box), 1e4)[1]
    lp = LpStages(box).interval(1e4)[1]
    np.testing.assert_allclose(ref, lp, rtol=1e-9)
    col = np.where(np.arange(k) < k // 2, 1.0, 1e-4)
    lam = 10.0 ** np.random.default_rng(k).uniform(-3, 3, size=(1, m))
    scaled = dataclasses.replace(
        box,
        A=box.A * lam,
        Bx=box.Bx * lam,
        C=box.C * lam,
        D=box.D * col * lam[..., None],
        mid0=box.mid0 * lam,
        mid1=box.mid1 * lam,
        rad0=box.rad0 * lam,
        rad1=box.rad1 * lam,
    )
    np.testing.assert_allclose(x_interval(eliminate_eta(scaled), 1e4)[1], ref, rtol=1e-9)


def test_holdability_is_decided_by_lps_where_elimination_does_not_apply(paper_problem):
    """A rank-deficient stretch where one row cannot be met at rest by any η (its
    η-coefficients are zero there): InfeasibleProblemError at that point, as the
    elimination would say where it applies; the same box with that row met holds."""
    import dataclasses

    from colift import InfeasibleProblemError
    from colift.planning.holdable import check_holdable

    pb = paper_problem
    box = synthetic_box(pb.N, 9, 6, seed=3)
    D = box.D.copy()
    D[100:200, :, -1] = D[100:200, :, 0]
    D[150, 4, :] = 0.0
    C = box.C.copy()
    C[150, 4] = 0.95  # |C| ≤ 1: held
    check_holdable(pb, dataclasses.replace(box, D=D, C=C))
    C[150, 4] = 1.5  # no η can help: |1.5| > 1
    with pytest.raises(InfeasibleProblemError, match=f"s={pb.s[150]:.6g}"):
        check_holdable(pb, dataclasses.replace(box, D=D, C=C))


def test_degenerate_optima_are_certified_without_highs(monkeypatch):
    """On `ur5-pair` at 3001 points the s̈-range LPs of the result sit on degenerate
    optimal faces: daqp's working set is short, and its least-squares multipliers leave
    a stationarity residual of about 1e-11 (the working set well conditioned, Σ|μ| ≈ 2).
    An absolute 1e-12 test sent 600 such LPs to HiGHS (1.6 ms each; 2290 at 10001
    points, 4.3 s). The certificate now weighs the residual by the size of the point:
    none falls back, and the ranges equal scipy's HiGHS on the plan's rows at the
    points that used to."""
    from oracles import sddot_range_lp

    from colift.problem.boxes import limit_boxes, rate_box

    calls = []
    fallback = LpStages._fallback

    def counted(self, *a, **k):
        calls.append(a[1])
        return fallback(self, *a, **k)

    monkeypatch.setattr(LpStages, "_fallback", counted)
    sc = load_scenario("ur5-pair").with_grid(3001)
    pb = build_problem(sc)
    res = plan(sc, "optimal", problem=pb, check=False)
    assert res.status == "ok" and calls == []
    parts = [torque_box(pb)] + [b for b in (limit_boxes(pb), rate_box(pb)) if b is not None]
    box = BoxRows.stack(*parts)
    x = res.sdot**2
    for i in [*range(575, 582), *range(2979, 2995, 3)]:
        lo, hi = sddot_range_lp(box, i, x[i])
        assert res.sddot_range[i, 0] == pytest.approx(lo, rel=1e-7, abs=1e-7), i
        assert res.sddot_range[i, 1] == pytest.approx(hi, rel=1e-7, abs=1e-7), i


@pytest.mark.parametrize(("delta", "L"), [(1e-10, 1e6), (1e-10, 1e8), (2e-10, 1e8)])
def test_a_nearly_stationary_face_reaching_far_is_not_certified(delta, L):
    """A hostile test's LP (η rotated, all coefficients O(1)): max ṡ² with |x + η₁| ≤ 1,
    0 ≤ η₁ + δη₂ ≤ 10, |η₂| ≤ L; the optimum 1 + δL lies far along a face on which the
    objective improves at slope δ. daqp stops at x = 1 with a stationarity residual of
    about δ, which a certificate weighing it by the size of daqp's point accepted (an
    MVC 1e-4 to 2e-2 too low); weighed by how far the feasible set reaches, it is
    refused and HiGHS solves the LP: the MVC is exact and T equals the elimination's."""
    N, th = 51, 1.0
    Q = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    z = np.zeros((N, 5))
    A, Bx, D = z.copy(), z.copy(), np.zeros((N, 5, 2))
    mid0, rad0 = z.copy(), z.copy()
    Bx[:, 0], D[:, 0], rad0[:, 0] = 1.0, np.array([1.0, 0.0]) @ Q, 1.0
    D[:, 1], mid0[:, 1], rad0[:, 1] = np.array([1.0, delta]) @ Q, 5.0, 5.0
    D[:, 2], rad0[:, 2] = np.array([0.0, 1.0]) @ Q, L
    A[:, 3], rad0[:, 3] = 1.0, 20.0
    D[:, 4], rad0[:, 4] = np.array([1.0, 0.0]) @ Q, 10.0
    box = BoxRows(A, Bx, z.copy(), D, mid0, z.copy(), rad0, z.copy(), tuple("abcde"))
    xmax = LpStages(box).interval(1e4)[1]
    exact = mvc_lp(box, 0)[0]
    assert exact == pytest.approx(1.0 + delta * L, rel=1e-6)
    np.testing.assert_allclose(xmax, exact, rtol=1e-6)
    s = np.linspace(0.0, 1.0, N)
    el = RowsStages(eliminate_eta(box)).reachability(s, x_cap=1e4)
    assert _T(LpStages(box).reachability(s, x_cap=1e4), s) == pytest.approx(_T(el, s), rel=1e-6)


def test_daqp_infeasible_at_an_edge_is_confirmed_by_highs(monkeypatch):
    """`curve` with all four [limits] at 101 points (auto → stage LPs), no check: at
    s-index 26 ṡ² sits on the MVC and daqp, by its tolerance, calls the forward LP and
    the s̈-range LPs infeasible. Trusted, the forward pass left the box unchecked there:
    status ok with the enforced internal moment at 104.7 % of its limit and T 0.5 %
    too fast (a hostile test). HiGHS now confirms every infeasible answer; the plan
    holds every limit and equals the elimination's. With the confirmation disabled, the
    last guard at the grid points must report the excess instead of ok."""
    sc = load_scenario("curve").with_grid(101).with_limits(**ALL_LIMITS)
    r = plan(sc, "optimal", check=False)
    el = plan(
        sc.with_planner(optimal_method="eliminate", discretization="collocation"),
        "optimal",
        check=False,
    )
    assert r.status == "ok" and all(v["satisfied"] for v in r.limit_checks.values())
    assert r.traversal_time == pytest.approx(el.traversal_time, rel=1e-9)
    assert np.all(r.sddot_range[:, 0] <= r.sddot_range[:, 1])

    monkeypatch.setattr(LpStages, "_confirm_infeasible", lambda self, i, key, lo, hi: None)
    bad = plan(sc, "optimal", check=False)
    assert bad.status == "limits_exceeded"
    assert "of its limit at the grid point" in bad.message and "check=False" in bad.message


def test_tiny_eta_columns_do_not_make_a_false_infeasibility():
    """η in units a million times apart (columns of D scaled by 3e-6 … 0.14, a hostile
    test's box): daqp called stages infeasible that are not, and the plan stopped with
    "no admissible speed" (an MVC of 0 where HiGHS finds 580). Confirmed by HiGHS, the
    MVC and the time are those of the unscaled box's elimination."""
    col = np.array([7.72e-6, 0.0827, 0.0126, 0.0528, 1.41e-5, 0.0652, 1.41e-5, 3.09e-6, 0.135])
    box = synthetic_box(41, 12, 9, seed=980941)
    scaled = dataclasses.replace(box, D=box.D * col)
    s = np.linspace(0.0, 1.0, 41)
    xmax = LpStages(scaled).interval(1e4)[1]
    assert xmax[22] == pytest.approx(mvc_lp(scaled, 22)[0], rel=1e-7)
    el = RowsStages(eliminate_eta(box)).reachability(s, x_cap=1e4)
    T = _T(LpStages(scaled).reachability(s, x_cap=1e4), s)
    assert T == pytest.approx(_T(el, s), rel=1e-5)  # (the scaled LPs: 1.2e-6 measured)
