"""Grasp-map identities: W W⁺ = I, W B = 0, orthonormal smooth B, wrenches sum to F₀."""

from __future__ import annotations

import numpy as np
from oracles import panel_wrench_line

from colift import plan


def test_grasp_identities(paper_problem):
    gm = paper_problem.grasp
    eye3 = np.eye(3)
    assert np.allclose(gm.W @ gm.Wpinv, eye3, rtol=0, atol=1e-12)
    assert np.allclose(gm.W @ gm.B, 0.0, rtol=0, atol=1e-12)
    assert np.allclose(np.swapaxes(gm.B, 1, 2) @ gm.B, np.eye(3), rtol=0, atol=1e-12)
    assert np.allclose(gm.P @ gm.B, gm.B, rtol=0, atol=1e-12)
    # smooth in s: neighbouring bases differ by O(Δ)
    step = np.linalg.norm(np.diff(gm.B, axis=0), axis=(1, 2))
    assert step.max() < 20 * paper_problem.delta.max()


def test_grasp_matrix_structure(paper_problem):
    """Moment row: −r_y fx + r_x fy + n for each robot, r = R(θ) p."""
    pb = paper_problem
    th = pb.path.X[:, 2]
    for i, rob in enumerate(pb.scenario.robots):
        rx = np.cos(th) * rob.grasp[0] - np.sin(th) * rob.grasp[1]
        ry = np.sin(th) * rob.grasp[0] + np.cos(th) * rob.grasp[1]
        assert np.allclose(pb.grasp.W[:, 2, 3 * i], -ry)
        assert np.allclose(pb.grasp.W[:, 2, 3 * i + 1], rx)


def test_wrenches_sum_to_panel_wrench(paper, paper_problem):
    """W F = F₀, with F₀ = (m ẍ, m(ÿ + g), I θ̈) derived by hand for the straight path
    (not the code's own ``panel_wrench``, which the plan's W⁺F₀ is built from)."""
    res = plan(paper, "none", problem=paper_problem)
    F0 = panel_wrench_line(paper, np.append(res.sddot, res.sddot_end), res.sdot**2)
    assert np.allclose(
        paper_problem.wrench.at(np.append(res.sddot, res.sddot_end), res.sdot**2),
        F0,
        rtol=1e-12,
        atol=1e-9,
    )
    total = np.einsum(
        "nij,nj->ni",
        paper_problem.grasp.W,
        res.wrenches.transpose(1, 0, 2).reshape(paper_problem.N, -1),
    )
    assert np.allclose(total, F0, rtol=1e-10, atol=1e-8)
    assert np.allclose(res.internal, 0.0)


def test_newton_schulz_polar_factor_is_the_svd_one():
    """The batched polar factor of the null basis equals U Vᵀ of an SVD (scipy-free
    oracle: numpy's LAPACK), and is refused where convergence is not certain."""
    from colift.core.wrench import _polar_newton_schulz

    rng = np.random.default_rng(11)
    Q, _ = np.linalg.qr(rng.normal(size=(200, 9, 6)))
    M = Q @ (np.eye(6) + 0.03 * rng.normal(size=(200, 6, 6)))  # near-orthonormal columns
    U, _, Vt = np.linalg.svd(M, full_matrices=False)
    np.testing.assert_allclose(_polar_newton_schulz(M), U @ Vt, rtol=0, atol=1e-13)
    assert _polar_newton_schulz(0.3 * M) is None  # singular values near 0.3: not certain


def test_null_basis_stays_smooth_through_a_full_turn_of_a_wide_panel():
    """Grasps 6 m apart turned once round: the null space turns so far from the one at
    s = 0 (the smallest eigenvalue of the polar Gram matrix falls to 4e-6) that a basis
    projected from that fixed reference would flip sign where the Gram matrix is nearly
    singular; the chained basis must stay continuous (each step of B of the order of
    the turn per step, hand bound 3Δθ), orthonormal and in null(W). Built here from
    the grasp offsets by hand, not from a scenario."""
    from colift.core.wrench import grasp_pinv, null_basis
    from colift.robots.planar.grasp import grasp_matrix

    th = np.linspace(0.0, 2.0 * np.pi, 721)
    c, s = np.cos(th), np.sin(th)
    r = np.zeros((th.size, 2, 2))
    for i, gx in enumerate((-3.0, 3.0)):  # R(θ) (gx, 0)
        r[:, i, 0], r[:, i, 1] = c * gx, s * gx
    W = grasp_matrix(r)
    B = null_basis(W, grasp_pinv(W))
    np.testing.assert_allclose(W @ B, 0.0, rtol=0, atol=1e-12)
    eye = np.broadcast_to(np.eye(3), (721, 3, 3))
    np.testing.assert_allclose(np.swapaxes(B, 1, 2) @ B, eye, rtol=0, atol=1e-12)
    step = np.linalg.norm(np.diff(B, axis=0), axis=(1, 2))
    assert step.max() < 3.0 * (th[1] - th[0])
