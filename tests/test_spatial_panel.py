"""Panel wrench F₀ against Pinocchio's RNEA of the panel as a free-flying body; grasp map
identities (W W⁺ = I, W B = 0, wrenches summing to F₀ by explicit cross products)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from colift.core.path import PanelPath, sample_pose
from colift.errors import ScenarioError
from colift.robots.spatial.grasp import grasp_map_spatial, grasp_offsets
from colift.robots.spatial.panel import PanelSpec, panel_wrench_spatial

PATH = PanelPath(
    "spline",
    ((0.55, 0.0, 0.12), (0.53, 0.03, 0.22), (0.50, 0.02, 0.32), (0.3, 0.1, 0.4)),
    ((0.0, 0.0, 0.0), (0.35, 0.24, 0.15), (-0.2, 0.5, 0.9), (0.3, 0.1, 1.6)),
)
FULL_INERTIA = np.array([[0.21, 0.01, -0.02], [0.01, 0.12, 0.005], [-0.02, 0.005, 0.29]])


def _free_flyer(panel, g):
    model = pin.Model()
    model.gravity.linear = np.array([0.0, 0.0, -g])
    jid = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "panel")
    model.appendBodyToJoint(
        jid, pin.Inertia(panel.mass, np.array(panel.com), panel.inertia), pin.SE3.Identity()
    )
    return model


@pytest.mark.parametrize(
    "panel",
    [
        PanelSpec(mass=4.0, com=(0, 0, 0), inertia=(0.213338667, 0.083338667, 0.296666667)),
        PanelSpec(mass=7.5, com=(0.1, -0.05, 0.02), inertia=FULL_INERTIA),
    ],
    ids=["demo", "offset-com-full-inertia"],
)
def test_panel_wrench_against_free_flyer_rnea(panel):
    g = 9.81
    s = np.linspace(0, 1, 23)
    ps = sample_pose(PATH, s)
    fw = panel_wrench_spatial(panel, ps, g)
    model = _free_flyer(panel, g)
    data = model.createData()
    rng = np.random.default_rng(1)
    for k in range(len(s)):
        sd, sdd = rng.uniform(0.2, 3.0), rng.uniform(-5, 5)
        R = ps.R[k]
        pd = ps.dp[k] * sd
        pdd = ps.dp[k] * sdd + ps.ddp[k] * sd**2
        w = ps.w1[k] * sd
        wd = ps.w1[k] * sdd + ps.w2[k] * sd**2
        vb, wb = R.T @ pd, R.T @ w  # free-flyer velocity: local frame
        q = np.concatenate([ps.p[k], Rotation.from_matrix(R).as_quat()])  # (x, y, z, w)
        v = np.concatenate([vb, wb])
        a = np.concatenate([R.T @ pdd - np.cross(wb, vb), R.T @ wd])
        tau = pin.rnea(model, data, q, v, a)  # wrench on the panel, local axes, at its origin
        f = R @ tau[:3]
        n_origin = R @ tau[3:]
        n_com = n_origin - np.cross(R @ np.array(panel.com), f)
        F0 = fw.A0[k] * sdd + fw.B0[k] * sd**2 + fw.C0[k]
        assert np.allclose(F0, np.concatenate([f, n_com]), rtol=0, atol=1e-10)


def test_panel_box_size_from_inertia():
    p = PanelSpec(mass=4.0, com=(0, 0, 0), inertia=(0.213338667, 0.083338667, 0.296666667))
    assert np.allclose(p.box_size(), [0.5, 0.8, 0.004], rtol=0, atol=1e-6)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"mass": 0.0}, "object.mass"),
        ({"mass": float("nan")}, "object.mass"),
        ({"com": (0, 0)}, "object.com"),
        ({"inertia": (1.0, 1.0)}, "object.inertia"),
        ({"inertia": (1.0, 1.0, 3.0)}, "object.inertia"),  # triangle inequality
        ({"inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]}, "object.inertia"),  # not symmetric
    ],
)
def test_bad_panel(kw, field):
    d = dict(mass=1.0, com=(0, 0, 0), inertia=(1.0, 1.0, 1.0))
    d.update(kw)
    with pytest.raises(ScenarioError) as e:
        PanelSpec(**d)
    assert e.value.field == field


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_grasp_map_identities(n):
    rng = np.random.default_rng(n)
    s = np.linspace(0, 1, 41)
    ps = sample_pose(PATH, s)
    com = (0.05, -0.02, 0.01)
    grasp = rng.uniform(-0.5, 0.5, size=(n, 3))
    r = grasp_offsets(ps, com, grasp)
    assert np.allclose(r[7, 1 % n], ps.R[7] @ (grasp[1 % n] - com))
    gm = grasp_map_spatial(r)
    k = 6 * (n - 1)
    assert gm.W.shape == (41, 6, 6 * n) and gm.B.shape == (41, 6 * n, k)
    assert np.allclose(gm.W @ gm.Wpinv, np.eye(6), rtol=0, atol=1e-12)
    assert np.allclose(gm.W @ gm.B, 0, rtol=0, atol=1e-12)
    assert np.allclose(np.swapaxes(gm.B, 1, 2) @ gm.B, np.eye(k), rtol=0, atol=1e-12)
    if n > 1:  # smooth along s: neighbouring bases differ by O(Δs)
        assert np.abs(np.diff(gm.B, axis=0)).max() < 0.2
    # each robot's wrench at its grasp point sums to F₀ about the COM (explicit moments)
    F0 = rng.normal(size=(41, 6))
    eta = rng.normal(size=(41, k))
    F = np.einsum("nij,nj->ni", gm.Wpinv, F0) + np.einsum("nij,nj->ni", gm.B, eta)
    F = F.reshape(41, n, 6)
    force = F[:, :, :3].sum(axis=1)
    moment = (np.cross(r, F[:, :, :3]) + F[:, :, 3:]).sum(axis=1)
    assert np.allclose(np.concatenate([force, moment], axis=1), F0, rtol=0, atol=1e-12)


def test_null_basis_is_continuous_on_a_full_turn():
    """A path whose yaw turns a full revolution: B must not jump (sign or order flips)."""
    path = PanelPath("line", ((0, 0, 0), (0.2, 0, 0)), ((0, 0, 0), (0.3, 0.2, 3.0)))
    ps = sample_pose(path, np.linspace(0, 1, 301))
    gm = grasp_map_spatial(grasp_offsets(ps, (0, 0, 0), [(0, -0.4, 0), (0, 0.4, 0), (0.3, 0, 0)]))
    step = np.linalg.norm(np.diff(gm.B, axis=0), axis=(1, 2))
    assert step.max() < 5 * np.median(step) + 1e-12


@pytest.mark.parametrize("n", [2, 3, 4])
def test_closed_form_pinv_is_the_moore_penrose_inverse(n):
    """The Schur-complement W⁺ (used at every check point) against numpy's SVD pinv:
    a wrong block (a sign of [r_i]×, a missing A²/n) gives another right inverse or
    none, not this one."""
    from colift.robots.spatial.grasp import grasp_matrix_spatial, grasp_pinv_spatial

    r = np.random.default_rng(n).normal(scale=0.5, size=(200, n, 3))
    W = grasp_matrix_spatial(r)
    np.testing.assert_allclose(grasp_pinv_spatial(r), np.linalg.pinv(W), rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_grasp_action_is_W_and_its_moore_penrose_inverse(n):
    """The check's grasp map in closed form (SpatialGraspAction) against the matrices:
    ``W F`` by explicit cross products of the definition, ``W⁺ v`` against numpy's SVD
    pinv. (A sign of ``r_i ×`` in ``W_iᵀ``, a missing ``c cᵀ/n`` in the Schur complement
    or a swapped cofactor gives another right inverse or none.)"""
    from colift.robots.spatial.grasp import SpatialGraspAction, grasp_matrix_spatial

    rng = np.random.default_rng(10 + n)
    r = rng.normal(scale=0.6, size=(120, n, 3))
    g = SpatialGraspAction(r)
    F, v = rng.normal(size=(120, 6 * n)), rng.normal(size=(120, 6))
    f = F.reshape(120, n, 6)
    WF = np.concatenate(
        [f[:, :, :3].sum(axis=1), (np.cross(r, f[:, :, :3]) + f[:, :, 3:]).sum(axis=1)], axis=1
    )
    np.testing.assert_allclose(g.times(F), WF, rtol=0, atol=1e-12)
    pinv = np.linalg.pinv(grasp_matrix_spatial(r))
    np.testing.assert_allclose(
        g.pinv_times(v), np.einsum("mij,mj->mi", pinv, v), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(g.Wpinv, pinv, rtol=0, atol=1e-12)
