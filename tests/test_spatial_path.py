"""SE(3) path: rpy convention, geodesic line, spline, and ω′, ω″, p′, p″ by finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

from colift.core.path import PanelPath, attached, sample_pose
from colift.core.pose import pose_from_xyz_rpy, rotation_from_rpy, skew
from colift.errors import ScenarioError

SPLINE = PanelPath(
    "spline",
    ((0.55, 0.0, 0.12), (0.53, 0.03, 0.22), (0.50, 0.02, 0.32), (0.4, -0.1, 0.3)),
    ((0.0, 0.0, 0.0), (0.05, 0.4, 0.15), (-0.3, 0.10, 0.25), (0.2, -0.5, 1.2)),
)
LINE = PanelPath(
    "line", ((0.1, 0.2, 0.3), (0.5, -0.2, 0.6)), ((0.3, -0.2, 0.1), (-0.4, 0.6, 1.9))
)


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def test_rpy_is_urdf_convention():
    r, p, y = 0.3, -0.7, 2.1
    assert np.allclose(rotation_from_rpy((r, p, y)), _rz(y) @ _ry(p) @ _rx(r), rtol=0, atol=1e-15)
    T = pose_from_xyz_rpy((1, 2, 3), (r, p, y))
    assert np.allclose(T.translation, [1, 2, 3])


def test_skew():
    a, b = np.array([0.3, -1.0, 2.0]), np.array([-0.5, 0.2, 0.9])
    assert np.allclose(skew(a) @ b, np.cross(a, b))


def _fd_omega(R, h):
    """World angular rate from R(s) samples: log(R(s+h) R(s−h)ᵀ) / 2h (central)."""
    rel = Rotation.from_matrix(R[2:] @ np.swapaxes(R[:-2], 1, 2))
    return rel.as_rotvec() / (2 * h)


@pytest.mark.parametrize("path", [LINE, SPLINE], ids=["line", "spline"])
def test_rates_against_finite_differences(path):
    h = 1e-5
    s = np.linspace(0.05, 0.95, 13)
    for sk in s:
        ss = np.array([sk - h, sk, sk + h])
        ps = sample_pose(path, ss)
        w1_fd = _fd_omega(ps.R, h)[0]
        assert np.allclose(ps.w1[1], w1_fd, rtol=0, atol=1e-7)
        # dR/ds = [ω′]× R
        dR = (ps.R[2] - ps.R[0]) / (2 * h)
        assert np.allclose(dR, skew(ps.w1[1]) @ ps.R[1], rtol=0, atol=1e-7)
        assert np.allclose(ps.w2[1], (ps.w1[2] - ps.w1[0]) / (2 * h), rtol=0, atol=1e-5)
        assert np.allclose(ps.dp[1], (ps.p[2] - ps.p[0]) / (2 * h), rtol=0, atol=1e-8)
        assert np.allclose(ps.ddp[1], (ps.dp[2] - ps.dp[0]) / (2 * h), rtol=0, atol=1e-5)


def test_scipy_rates_are_body_frame():
    """Negative control: scipy's unrotated rates fail the FD check on this path, so the
    rotation by R(s) in ``sample_pose`` is what makes the test above pass."""
    knots = np.linspace(0, 1, len(SPLINE.rpy))
    rs = RotationSpline(knots, Rotation.from_matrix([rotation_from_rpy(a) for a in SPLINE.rpy]))
    h, sk = 1e-5, 0.6
    R = rs([sk - h, sk, sk + h]).as_matrix()
    fd = _fd_omega(R, h)[0]
    assert not np.allclose(rs(sk, 1), fd, rtol=0, atol=1e-3)
    assert np.allclose(R[1] @ rs(sk, 1), fd, rtol=0, atol=1e-7)


def test_line_is_geodesic():
    s = np.linspace(0, 1, 11)
    ps = sample_pose(LINE, s)
    R0, R1 = (rotation_from_rpy(a) for a in LINE.rpy)
    assert np.allclose(ps.R[0], R0) and np.allclose(ps.R[-1], R1)
    assert np.allclose(ps.p[0], LINE.xyz[0]) and np.allclose(ps.p[-1], LINE.xyz[1])
    phi = Rotation.from_matrix(R0.T @ R1).as_rotvec()
    for k, sk in enumerate(s):
        assert np.allclose(ps.R[k], R0 @ Rotation.from_rotvec(sk * phi).as_matrix())
    assert np.allclose(ps.w1, R0 @ phi) and np.allclose(ps.w2, 0)


def test_spline_interpolates_waypoints():
    ps = sample_pose(SPLINE, np.linspace(0, 1, 4))
    for k in range(4):
        assert np.allclose(ps.p[k], SPLINE.xyz[k], rtol=0, atol=1e-12)
        assert np.allclose(ps.R[k], rotation_from_rpy(SPLINE.rpy[k]), rtol=0, atol=1e-12)
    assert np.allclose(ps.ddp[[0, -1]], 0, rtol=0, atol=1e-12)  # natural end conditions


def test_attached_frame_against_finite_differences():
    off, Roff = np.array([0.2, -0.35, 0.05]), rotation_from_rpy((np.pi, 0.1, -0.3))
    h, sk = 1e-5, 0.37
    ps = sample_pose(SPLINE, np.array([sk - h, sk, sk + h]))
    a = attached(ps, off, Roff)
    assert np.allclose(a.p[1], ps.p[1] + ps.R[1] @ off)
    assert np.allclose(a.R[1], ps.R[1] @ Roff)
    assert np.allclose(a.dp[1], (a.p[2] - a.p[0]) / (2 * h), rtol=0, atol=1e-8)
    assert np.allclose(a.ddp[1], (a.dp[2] - a.dp[0]) / (2 * h), rtol=0, atol=1e-5)
    assert np.allclose(a.w1[1], _fd_omega(a.R, h)[0], rtol=0, atol=1e-7)


@pytest.mark.parametrize(
    ("kind", "xyz", "rpy", "field"),
    [
        ("circle", ((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 0, 0)), "path.kind"),
        ("line", ((0, 0, 0), (1, 0)), ((0, 0, 0), (0, 0, 0)), "path.waypoints[1].xyz"),
        ("line", ((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 0, 0, 0)), "path.waypoints[1].rpy"),
        (
            "spline",
            ((0, 0, float("nan")), (1, 0, 0)),
            ((0, 0, 0), (0, 0, 0)),
            "path.waypoints[0].xyz",
        ),
        ("line", ((0, 0, 0), (1, 0, 0), (2, 0, 0)), ((0, 0, 0),) * 3, "path.waypoints"),
        ("line", ((0, 0, 0), (0, 0, 0)), ((0, 0, 0), (0, 0, 0)), "path.waypoints"),
    ],
)
def test_bad_paths(kind, xyz, rpy, field):
    with pytest.raises(ScenarioError) as e:
        PanelPath(kind, xyz, rpy)
    assert e.value.field == field
    assert "\n" not in str(e.value)


def test_one_pass_rotation_spline_equals_scipy():
    """sample_pose evaluates the orientation spline from its pieces in one pass;
    it must equal scipy's RotationSpline(s), (s, 1), (s, 2) everywhere: inside pieces,
    at and next to the knots (rotation vector ~0: the series branch), outside [0, 1]."""
    from colift.core.path import _rotation_spline_at, _splines

    _, rs, knot_R = _splines(SPLINE)
    t = rs.times
    s = np.concatenate(
        [np.linspace(-0.05, 1.05, 401), t, t + 1e-7, t - 1e-7, t + 2e-4, t[1:] - 3e-5]
    )
    R, w1, w2 = _rotation_spline_at(rs, knot_R, s)
    # rtol=0: assert_allclose's default rtol of 1e-7 let a series used up to |φ| = 0.1
    # (errors of 4e-9 in ω′ and 1.3e-7 in ω″) pass
    np.testing.assert_allclose(R, rs(s).as_matrix(), rtol=0, atol=1e-14)
    np.testing.assert_allclose(w1, rs(s, 1), rtol=0, atol=1e-13)
    np.testing.assert_allclose(w2, rs(s, 2), rtol=0, atol=1e-12)
