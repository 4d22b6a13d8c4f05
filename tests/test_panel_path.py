"""The panel's one path type: the paper's (x, y, θ) path is the in-plane restriction of
the SE(3) path (core/path.py), sampled in its own coordinates and embedded in SE(3).

The oracle for the restriction is the SE(3) sampler itself on the same waypoints
(geodesic line, scipy's RotationSpline), which shares no formula with the in-plane one."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from colift import ScenarioError, load_scenario
from colift.core.path import PanelPath, sample_in_plane, sample_pose

S = np.linspace(0.0, 1.0, 41)
LINE = [(1.2, 1.2, 0.3), (1.0, 2.1, -1.9)]  # turns by 2.2 rad < π
SPLINE = [(0.0, 0.0, 0.0), (0.4, 0.3, 0.8), (0.9, 0.2, 2.1), (1.3, 0.6, 2.6)]  # steps < π


def _se3_twin(path: PanelPath) -> PanelPath:
    """The same waypoints as a general SE(3) path (in_plane False)."""
    return PanelPath(path.kind, path.xyz, path.rpy)


def test_an_in_plane_line_is_the_se3_line():
    """Position, rotation and both rates of the restriction equal the SE(3) sampler's
    (geodesic) on the same waypoints while the turn is below π (a wrong sign of θ′ or a
    rotation built as Rz(−θ) fails here)."""
    plane = PanelPath.from_plane("line", LINE)
    a, b = sample_pose(plane, S), sample_pose(_se3_twin(plane), S)
    for name in ("p", "dp", "ddp", "R", "w1", "w2"):
        np.testing.assert_allclose(
            getattr(a, name), getattr(b, name), rtol=0, atol=1e-12, err_msg=name
        )


def test_an_in_plane_spline_is_natural_in_theta_where_the_se3_spline_is_not():
    """Same positions as the SE(3) spline; θ is the natural spline (θ″(0) = θ″(1) = 0)
    through the poses' θ, while RotationSpline about z starts and ends at the chord rates
    (the documented difference, so that `curve`'s numbers stay the paper's)."""
    plane = PanelPath.from_plane("spline", SPLINE)
    a, b = sample_pose(plane, S), sample_pose(_se3_twin(plane), S)
    for name in ("p", "dp", "ddp"):
        np.testing.assert_allclose(
            getattr(a, name), getattr(b, name), rtol=0, atol=1e-12, err_msg=name
        )
    assert abs(a.w2[0, 2]) < 1e-12 and abs(a.w2[-1, 2]) < 1e-12
    th = np.array([p[2] for p in SPLINE])
    chords = np.diff(th) * (len(th) - 1)
    np.testing.assert_allclose(b.w1[[0, -1], 2], chords[[0, -1]], rtol=1e-12)
    assert abs(a.w1[0, 2] - chords[0]) > 0.1  # the natural spline's end rate is not the chord's
    xs = sample_in_plane(plane, S)
    np.testing.assert_array_equal(xs.X[:, :2], a.p[:, :2])
    np.testing.assert_array_equal(xs.dX[:, 2], a.w1[:, 2])
    np.testing.assert_array_equal(xs.ddX[:, 2], a.w2[:, 2])


def test_in_plane_theta_against_finite_differences():
    """θ′ and θ″ of the in-plane spline by central differences of θ itself."""
    plane = PanelPath.from_plane("spline", SPLINE)
    s, h = np.linspace(0.05, 0.95, 19), 1e-5
    th = lambda v: sample_in_plane(plane, v).X[:, 2]  # noqa: E731
    xs = sample_in_plane(plane, s)
    np.testing.assert_allclose(xs.dX[:, 2], (th(s + h) - th(s - h)) / (2 * h), rtol=0, atol=1e-8)
    d2 = (th(s + h) - 2 * th(s) + th(s - h)) / h**2
    np.testing.assert_allclose(xs.ddX[:, 2], d2, rtol=0, atol=1e-4)


def test_embedding_is_rz_of_theta_at_zero_height():
    plane = PanelPath.from_plane("spline", SPLINE)
    a, xs = sample_pose(plane, S), sample_in_plane(plane, S)
    want = np.stack([pin.rpy.rpyToMatrix(0.0, 0.0, float(t)) for t in xs.X[:, 2]])
    np.testing.assert_allclose(a.R, want, rtol=0, atol=1e-15)
    assert not np.any(a.p[:, 2]) and not np.any(a.w1[:, :2]) and not np.any(a.w2[:, :2])


def test_a_turn_beyond_pi_keeps_the_turn_the_waypoints_spell():
    """0 → 4 rad: the restriction turns through 2 rad at s = 1/2; a rotation geodesic would
    take the short way (4 − 2π = −2.28 rad), which is why the restriction is a type."""
    plane = PanelPath.from_plane("line", [(0.0, 0.0, 0.0), (1.0, 0.0, 4.0)])
    mid = np.array([0.5])
    assert sample_in_plane(plane, mid).X[0, 2] == 2.0
    np.testing.assert_allclose(sample_pose(plane, mid).R[0], pin.rpy.rpyToMatrix(0, 0, 2.0))
    short = sample_pose(_se3_twin(plane), mid)
    np.testing.assert_allclose(short.R[0], pin.rpy.rpyToMatrix(0, 0, (4.0 - 2 * np.pi) / 2))


def test_a_full_turn_in_place_moves_in_the_plane_only():
    """The in-plane path that spins once moves the panel; as SE(3) waypoints it is one pose."""
    plane = PanelPath.from_plane("line", [(1.0, 1.0, 0.0), (1.0, 1.0, 2 * np.pi)])
    assert sample_in_plane(plane, np.array([1.0])).X[0, 2] == 2 * np.pi
    with pytest.raises(ScenarioError, match="same pose"):
        _se3_twin(plane)


@pytest.mark.parametrize(
    ("xyz", "rpy"),
    [
        (((0, 0, 0.1), (1, 0, 0)), ((0, 0, 0), (0, 0, 0))),
        (((0, 0, 0), (1, 0, 0)), ((0.2, 0, 0), (0, 0, 0))),
        (((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, -0.1, 0))),
    ],
)
def test_the_restriction_refuses_what_leaves_the_plane(xyz, rpy):
    with pytest.raises(ScenarioError) as e:
        PanelPath("line", xyz, rpy, in_plane=True)
    assert e.value.field.startswith("path.waypoints[") and "z = roll = pitch = 0" in str(e.value)


def test_the_paper_scenario_holds_the_restriction_with_its_poses():
    sc = load_scenario("paper")
    assert sc.path.in_plane and sc.path.kind == "line"
    assert [z for _, _, z in sc.path.xyz] == [0.0, 0.0]
    assert sc.path.waypoints == tuple(
        (p[0], p[1], a[2]) for p, a in zip(sc.path.xyz, sc.path.rpy, strict=True)
    )


def test_planar_arms_refuse_a_path_that_leaves_the_plane():
    import dataclasses

    sc = load_scenario("paper")
    se3 = PanelPath(sc.path.kind, sc.path.xyz, sc.path.rpy)  # same poses, not the restriction
    with pytest.raises(ScenarioError, match="in-plane PanelPath"):
        dataclasses.replace(sc, path=se3)


def test_an_se3_path_has_no_in_plane_poses():
    with pytest.raises(ScenarioError, match="not an in-plane path"):
        _ = PanelPath("line", ((0, 0, 0), (1, 0, 0)), ((0, 0, 0), (0, 0, 0))).waypoints
