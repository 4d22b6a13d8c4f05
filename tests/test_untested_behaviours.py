"""Behaviours no test checked (issue #24 §10): of 30 bugs planted one at a time into the
code new since the last audit, seven passed the whole suite. Each test here names the
behaviour, the planted bug it catches, and takes its expected value from an independent
source (scipy, a rotation identity, the plan's own node arrays, the Python twin of a
compiled kernel).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.spatial.transform import Rotation

from colift import load_scenario, plan
from colift.native import COMPILED
from colift.output.export import sample_at
from colift.topp.reachability import reachability
from colift.topp.rows import Rows, sddot_bounds

needs_c = pytest.mark.skipif(not COMPILED, reason="colift._passes was not built")


@pytest.fixture(scope="module")
def paper_optimal():
    return plan(load_scenario("paper").with_grid(201), "optimal")


def test_sampling_a_plan_at_its_node_times_reproduces_the_plan(paper_optimal) -> None:
    """At its own node times the exported (and replayed) motion is the plan's: s̈ of the
    interval that starts there, q̈ and the torques of the nodes (a sample that took the
    previous interval's s̈, or a torque from the wrong payload term, fails)."""
    res = paper_optimal
    k = np.arange(res.s.size - 1)
    tr = sample_at(res, res.t[k])
    np.testing.assert_allclose(tr.s, res.s[k], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.sddot, res.sddot[k], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tr.qdd, res.qdd[:, k], rtol=1e-9, atol=1e-9)
    U = np.array([r.torque_limits for r in res.scenario.robots])[:, None, :]
    np.testing.assert_allclose(tr.tau / U, res.torques[:, k] / U, rtol=0, atol=1e-9)


def test_exported_spatial_orientation_is_the_paths_rotation() -> None:
    """The exported panel pose is ``(x, y, z, qw, qx, qy, qz)``: read back as a
    scalar-first quaternion it is the path's own rotation (a scalar-last quaternion
    under these column names fails)."""
    sc = load_scenario("ur5-pair").with_grid(101)
    res = plan(sc, "none")
    tr = sample_at(res, np.linspace(0.0, res.traversal_time, 9))
    qw, qx, qy, qz = tr.panel[:, 3:7].T
    R = Rotation.from_quat(np.stack([qx, qy, qz, qw], axis=1)).as_matrix()
    _, ps, _ = sc.kind.sample(sc, tr.s)
    np.testing.assert_allclose(R, ps.R, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tr.panel[:, :3], ps.p, rtol=0, atol=1e-12)


def test_sddot_bounds_is_empty_where_a_speed_breaks_a_row_without_sddot() -> None:
    """A velocity row ``x ≤ 1`` has no s̈: at ``x = 2`` no s̈ is admissible (as the
    stage LPs say), at ``x = 0.5`` the torque rows' range is. Oracle: scipy's LP."""
    gu = np.array([[0.0, 1.0, -1.0]] * 2)  # velocity row, then u ≤ 5, u ≥ −5
    gx = np.array([[1.0, 0.3, 0.2]] * 2)
    g0 = np.array([[-1.0, -5.0, -5.0]] * 2)
    x = np.array([2.0, 0.5])
    got = sddot_bounds(gu, gx, g0, x)
    for i in range(2):
        A = gu[i][:, None]
        b = -(gx[i] * x[i] + g0[i])
        lo = linprog([1.0], A_ub=A, b_ub=b, bounds=[(None, None)], method="highs")
        hi = linprog([-1.0], A_ub=A, b_ub=b, bounds=[(None, None)], method="highs")
        if lo.status == 2:  # infeasible: the range must be empty
            assert got[i, 0] > got[i, 1], got[i]
        else:
            np.testing.assert_allclose(got[i], [lo.x[0], hi.x[0]], rtol=1e-12)
    assert got[0, 0] > got[0, 1]  # the case this test is for


@needs_c
def test_compiled_seed_test_rejects_a_seed_turned_by_pi() -> None:
    """A seed at the right tool position but turned by π about the tool axis (the last
    wrist joint + π) is not converged, for the compiled test as for the numpy one (a
    kernel that tests the position alone, or drops the trace test, accepts it)."""
    from test_native import _ur5_pair_seeds

    from colift.robots.spatial.chain import _seeded_batch

    arm, chain, tool, seeds = _ur5_pair_seeds(40)
    turned = seeds.copy()
    turned[::2, 5] += np.pi
    for backend in ("c", "python"):
        out = _seeded_batch(arm, chain, tool, turned, backend=backend)
        assert out is not None
        ok = out[0]
        assert not ok[::2].any(), backend
        assert ok[1::2].all(), backend  # the untouched seeds still converge


def _pinned_rows(N: int, rng: np.random.Generator) -> tuple[Rows, np.ndarray, tuple]:
    """Random stage rows, and an interval whose bounds coincide up to rounding at many
    stages (``xmin`` one or two ulp above ``xmax``): where the backward pass must clamp
    ``K_lo`` to ``K_hi``."""
    m = 4
    gu = np.concatenate([np.ones((N, m // 2)), -np.ones((N, m // 2))], axis=1)
    gu *= rng.uniform(0.5, 2.0, (N, m))
    gx = rng.uniform(-0.5, 0.5, (N, m))
    g0 = -rng.uniform(1.0, 3.0, (N, m))
    s = np.linspace(0.0, 1.0, N)
    xmax = rng.uniform(0.02, 0.08, N)  # every stage reachable from and to rest
    xmin = np.zeros(N)
    pinned = rng.random(N) < 0.2
    pinned[[0, -1]] = False
    xmin[pinned] = np.nextafter(np.nextafter(xmax[pinned], np.inf), np.inf)
    xmin[pinned] = np.where(
        rng.random(pinned.sum()) < 0.5, np.nextafter(xmax[pinned], np.inf), xmin[pinned]
    )
    return Rows(gu=gu, gx=gx, g0=g0), s, (xmin, xmax)


@needs_c
@pytest.mark.parametrize("seed", [0, 2, 3, 5, 7])
def test_compiled_backward_pass_never_leaves_k_lo_above_k_hi(seed: int) -> None:
    """Where a stage's bounds coincide up to rounding, the compiled backward pass clamps
    ``K_lo`` to ``K_hi`` as the Python pass does: bit for bit the same controllable sets
    and ``K_lo ≤ K_hi`` everywhere (a kernel without the clamp leaves K_lo an ulp above)."""
    rows, s, interval = _pinned_rows(60, np.random.default_rng(seed))
    out = {
        b: reachability(rows, s, x_cap=4.0, interval=interval, backend=b) for b in ("c", "python")
    }
    c, py = out["c"], out["python"]
    assert c.status == py.status
    np.testing.assert_array_equal(c.K_lo, py.K_lo)
    np.testing.assert_array_equal(c.K_hi, py.K_hi)
    both = np.isfinite(c.K_lo) & np.isfinite(c.K_hi)
    assert np.all(c.K_lo[both] <= c.K_hi[both])
    clamped = both & (interval[0] > interval[1])
    assert clamped.any()  # the case this test is for was reached
    np.testing.assert_array_equal(c.K_lo[clamped], c.K_hi[clamped])


def test_the_mujoco_panel_body_carries_a_non_diagonal_inertia() -> None:
    """The replay's panel body has the scenario's full inertia about its COM in panel
    axes: MuJoCo stores principal moments and their axes; rotated back they are the
    matrix given (every panel in the other tests is diagonal: a swapped off-diagonal
    element passed them). Oracle: the rotation identity R diag(p) Rᵀ."""
    import pinocchio as pin

    from colift.robots.spatial.mjcf import build_scene
    from colift.robots.spatial.panel import PanelSpec

    sc = load_scenario("ur5-pair")
    arms = [r.arm(sc.gravity) for r in sc.robots]
    inertia = np.array([[0.5, 0.11, 0.05], [0.11, 0.4, -0.02], [0.05, -0.02, 0.6]])
    panel = PanelSpec(mass=5.0, com=(0.01, -0.02, 0.03), inertia=inertia)
    scene = build_scene(arms, panel, pin.SE3.Identity(), meshes=False)
    m = scene.model
    b = m.body("panel").id
    R = Rotation.from_quat(np.roll(m.body_iquat[b], -1)).as_matrix()  # wxyz → xyzw
    np.testing.assert_allclose(R @ np.diag(m.body_inertia[b]) @ R.T, inertia, rtol=0, atol=1e-9)
    np.testing.assert_allclose(m.body_ipos[b], panel.com, rtol=0, atol=1e-12)
    assert m.body_mass[b] == pytest.approx(5.0)


def test_the_dual_bound_is_used_only_where_daqps_point_attains_it() -> None:
    """A stage LP's dual bound is the optimum only where daqp's point reaches it. Here
    max x subject to |x| ≤ 2, u + x ≤ 1.5, |u| ≤ 10 (optimum 2, scipy's HiGHS): the
    working set {u + x ≤ 1.5, u ≥ −10} is dual feasible and bounds x by 11.5; with a
    feasible point at x = 1 that bound is not attained and must not be returned (an MVC
    5.75 times too high); the working set {x ≤ 2} with a point on it gives the optimum."""
    from oracles import mvc_lp

    from colift.topp.rows import BoxRows
    from colift.topp.stage_lp import LpStages

    N, m = 3, 3
    z = np.zeros((N, m))
    A, Bx, mid0, rad0 = z.copy(), z.copy(), z.copy(), z.copy()
    Bx[:, 0], rad0[:, 0] = 1.0, 2.0  # |x| ≤ 2
    A[:, 1], Bx[:, 1], mid0[:, 1], rad0[:, 1] = 1.0, 1.0, -49.25, 50.75  # u + x ≤ 1.5
    A[:, 2], rad0[:, 2] = 1.0, 10.0  # |u| ≤ 10
    box = BoxRows(
        A, Bx, z.copy(), np.zeros((N, m, 1)), mid0, z.copy(), rad0, z.copy(), ("a", "b", "c")
    )
    assert mvc_lp(box, 0)[0] == pytest.approx(2.0)
    lp = LpStages(box)
    lo, hi = lp._bounds(0, 1e4)
    c = lp._c["max_x"]
    rows = {"x": 3, "u+x": 4, "u": 5}  # after the simple bounds of (u, x, η)
    lam = np.zeros(lo.size)
    lam[rows["u+x"]], lam[rows["u"]] = 1.0, -1.0  # upper side / lower side active
    assert lp._dual_value(0, c, lo, hi, np.array([-5.0, 1.0, 0.0]), lam) is None
    lam = np.zeros(lo.size)
    lam[rows["x"]] = 1.0
    got = lp._dual_value(0, c, lo, hi, np.array([-1.0, 2.0, 0.0]), lam)
    assert got == pytest.approx(2.0, rel=1e-12)
