"""The panel frame's path ``T_o(s) ∈ SE(3)`` and its s-derivatives (design.md §8).

``line``: position linear in ``s``, orientation on the geodesic
``R(s) = R₀ exp(s log(R₀ᵀR₁))``. ``spline``: knots ``k/(K−1)``; position by a natural
cubic spline per coordinate, orientation by :class:`scipy.spatial.transform.RotationSpline`.

Rates are world axes: ``ω′`` with ``dR/ds = [ω′]× R`` and ``ω″ = dω′/ds``. scipy's
``RotationSpline(s, 1)``/``(s, 2)`` are body-frame rates; ``ω′ = R ω′_body`` and,
because ``ω′ × ω′ = 0``, also ``ω″ = R ω″_body``.

The spline's orientation and rates are evaluated in one pass from the spline's own
pieces (:func:`_rotation_spline_at`: the knot rotations ``R_k``, the rotation vector
``φ(s)`` of each piece and scipy's formulas for the rates), equal to
``RotationSpline.__call__`` to round-off (tested) at a third of its cost: its three
calls evaluate ``φ`` three times, and composing ``R_k exp(φ)`` through ``Rotation``
costs more than the rest together.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from ...errors import ScenarioError
from ...fields import given
from .pose import check_vector, cross_rows, rotation_from_rpy

__all__ = ["PathKind", "PathSamples3D", "SpatialPath", "attached", "sample_spatial_path"]

PathKind = Literal["line", "spline"]
_KINDS = ("line", "spline")
#: A path whose waypoints all agree to this [m or rad] does not move.
MIN_PATH_MOVE = 1e-9


@dataclass(frozen=True)
class SpatialPath:
    """A panel-frame path through waypoints ``(xyz, rpy)``.

    Attributes
    ----------
    kind
        ``"line"`` (exactly two waypoints: start, end) or ``"spline"`` (at least two).
    xyz, rpy
        Waypoint positions [m] and URDF roll-pitch-yaw [rad], shape (K, 3) as tuples.
    """

    kind: PathKind
    xyz: tuple[tuple[float, float, float], ...]
    rpy: tuple[tuple[float, float, float], ...]

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {self.kind!r}")
        if len(self.xyz) != len(self.rpy):
            raise ScenarioError(
                "path.waypoints", f"{len(self.xyz)} xyz but {len(self.rpy)} rpy entries"
            )
        K = len(self.xyz)
        if self.kind == "line" and K != 2:
            raise ScenarioError("path.waypoints", f"a line has a start and an end, got {K} poses")
        if K < 2:
            raise ScenarioError("path.waypoints", f"expected at least 2 waypoints, got {K}")
        xyz = tuple(
            tuple(float(c) for c in check_vector(v, 3, f"path.waypoints[{k}].xyz"))
            for k, v in enumerate(self.xyz)
        )
        rpy = tuple(
            tuple(float(c) for c in check_vector(v, 3, f"path.waypoints[{k}].rpy"))
            for k, v in enumerate(self.rpy)
        )
        object.__setattr__(self, "xyz", xyz)
        object.__setattr__(self, "rpy", rpy)
        P = np.asarray(xyz)
        Rs = Rotation.from_matrix([rotation_from_rpy(a) for a in rpy])
        move = max(
            float(np.max(np.abs(P[1:] - P[0]))),
            float(np.max((Rs[1:] * Rs[0].inv()).magnitude())),
        )
        if not move > MIN_PATH_MOVE:
            raise ScenarioError(
                "path.waypoints",
                f"all waypoints are the same pose {given(xyz[0])}, {given(rpy[0])}",
            )

    @cached_property
    def _splines(self) -> tuple[CubicSpline, RotationSpline, np.ndarray]:
        """See :func:`_splines`."""
        P = np.asarray(self.xyz, dtype=float)
        Rk = Rotation.from_matrix([rotation_from_rpy(a) for a in self.rpy])
        knots = np.linspace(0.0, 1.0, P.shape[0])
        rs = RotationSpline(knots, Rk)
        return CubicSpline(knots, P, axis=0, bc_type="natural"), rs, rs.rotations.as_matrix()

    @staticmethod
    def from_waypoints(
        kind: PathKind, waypoints: Sequence[dict[str, Sequence[float]]]
    ) -> SpatialPath:
        """From TOML-like tables ``[{xyz = [...], rpy = [...]}, ...]``."""
        for k, w in enumerate(waypoints):
            if not isinstance(w, dict) or set(w) != {"xyz", "rpy"}:
                raise ScenarioError(f"path.waypoints[{k}]", f"expected {{xyz, rpy}}, got {w!r}")
        return SpatialPath(
            kind=kind,
            xyz=tuple(tuple(w["xyz"]) for w in waypoints),  # type: ignore[misc]
            rpy=tuple(tuple(w["rpy"]) for w in waypoints),  # type: ignore[misc]
        )


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class PathSamples3D:
    """A frame's pose and its s-derivatives on the grid (world axes).

    Attributes
    ----------
    s
        Grid, shape (N,).
    p, dp, ddp
        Origin ``p``, ``p′``, ``p″``, shape (N, 3) [m].
    R
        Orientation, shape (N, 3, 3).
    w1, w2
        ``ω′`` and ``ω″`` in world axes, shape (N, 3) [rad].
    """

    s: np.ndarray
    p: np.ndarray
    dp: np.ndarray
    ddp: np.ndarray
    R: np.ndarray
    w1: np.ndarray
    w2: np.ndarray

    @cached_property
    def twist1(self) -> np.ndarray:
        """``X′ = (p′, ω′)``, shape (N, 6), Pinocchio's (linear, angular) order (formed
        once, read-only: the joint paths share it)."""
        return _frozen(np.concatenate([self.dp, self.w1], axis=1))

    @cached_property
    def twist2(self) -> np.ndarray:
        """``X″ = (p″, ω″)``, shape (N, 6) (formed once, read-only)."""
        return _frozen(np.concatenate([self.ddp, self.w2], axis=1))


def _splines(path: SpatialPath) -> tuple[CubicSpline, RotationSpline, np.ndarray]:
    """The position and orientation splines of a ``spline`` path and the orientation
    spline's knot rotations as matrices (built once per path object: the check samples
    the same path again and again; an ``lru_cache`` would hash the waypoints each call)."""
    return path._splines


def _rotation_spline_at(
    rs: RotationSpline, knot_R: np.ndarray, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``rs(s).as_matrix()``, ``rs(s, 1)`` and ``rs(s, 2)`` (body rates) in one pass.

    On the piece ``k`` that holds ``s`` (scipy's choice: ``searchsorted(…, "right") − 1``
    clipped to the pieces), ``R = R_k exp([φ]×)`` with ``φ`` the piece's cubic rotation
    vector; ``ω_body = A(φ) φ′`` and ``ω′_body = A(φ) φ″ + n(φ, φ′)`` with scipy's
    ``A(φ) v = v − k₁ φ × v + k₂ φ × (φ × v)`` and nonlinear term ``n``, including its
    series below ``|φ| = 1e-4``.
    """
    phi, dphi, ddphi = rs.interpolator(s), rs.interpolator(s, 1), rs.interpolator(s, 2)
    k = np.clip(np.searchsorted(rs.times, s, side="right") - 1, 0, rs.times.shape[0] - 2)
    R = knot_R[k] @ Rotation.from_rotvec(phi).as_matrix()
    th = np.sqrt(np.einsum("ni,ni->n", phi, phi))
    big = th > 1e-4
    t = np.where(big, th, 1.0)  # the series decide where th is small
    sn, cs = np.sin(t), np.cos(t)
    t2 = th * th
    k1 = np.where(big, (1 - cs) / t**2, 0.5 - t2 / 24)
    k2 = np.where(big, (t - sn) / t**3, 1 / 6 - t2 / 120)
    n1 = np.where(big, (-t * sn - 2 * (cs - 1)) / t**4, 1 / 12 - t2 / 180)
    n2 = np.where(big, (-2 * t + 3 * sn - t * cs) / t**5, -1 / 60 + t2 / 12604)

    def rate(v: np.ndarray) -> np.ndarray:  # φ × (φ × v) = φ (φ·v) − θ² v
        pv = np.einsum("ni,ni->n", phi, v)[:, None]
        return v - k1[:, None] * cross_rows(phi, v) + k2[:, None] * (phi * pv - t2[:, None] * v)

    cp = cross_rows(phi, dphi)
    dp = np.einsum("ni,ni->n", phi, dphi)[:, None]
    quadratic = n1[:, None] * cp + n2[:, None] * cross_rows(phi, cp)
    nonlinear = dp * quadratic + k2[:, None] * cross_rows(dphi, cp)
    return R, rate(dphi), rate(ddphi) + nonlinear


def sample_spatial_path(path: SpatialPath, s: np.ndarray) -> PathSamples3D:
    """``T_o(s)``, ``p′``, ``p″``, ``ω′``, ``ω″`` at every ``s`` (shape (N,))."""
    s = np.asarray(s, dtype=float)
    if path.kind == "line":
        P = np.asarray(path.xyz, dtype=float)
        Rk = Rotation.from_matrix([rotation_from_rpy(a) for a in path.rpy])
        d = P[1] - P[0]
        p = P[0] + s[:, None] * d
        dp = np.broadcast_to(d, p.shape).copy()
        ddp = np.zeros_like(p)
        phi = (Rk[0].inv() * Rk[1]).as_rotvec()  # log(R₀ᵀR₁), body axes of R₀
        R = (Rk[0] * Rotation.from_rotvec(s[:, None] * phi)).as_matrix()
        w1 = np.broadcast_to(Rk[0].apply(phi), p.shape).copy()  # R(s) φ = R₀ φ
        w2 = np.zeros_like(p)
    else:
        cs, rs, knot_R = _splines(path)
        p, dp, ddp = cs(s), cs(s, 1), cs(s, 2)
        R, wb1, wb2 = _rotation_spline_at(rs, knot_R, s)
        w1 = np.einsum("nij,nj->ni", R, wb1)
        w2 = np.einsum("nij,nj->ni", R, wb2)
    return PathSamples3D(s=s, p=p, dp=dp, ddp=ddp, R=R, w1=w1, w2=w2)


def attached(
    ps: PathSamples3D, offset: np.ndarray, rotation: np.ndarray | None = None
) -> PathSamples3D:
    """Kinematics of a frame rigidly attached to the path's frame.

    Its origin is ``offset`` (3,) [m] in the path frame and its axes are
    ``R(s) rotation`` (3, 3; identity by default). With ``r = R(s) offset``:
    ``p + r``, ``p′ + ω′ × r``, ``p″ + ω″ × r + ω′ × (ω′ × r)``; ``ω′``, ``ω″`` unchanged.
    Use it for the COM (``offset = com``) and for each tool frame (the grasp pose).
    """
    N = ps.R.shape[0]
    Rflat = ps.R.reshape(-1, 3)  # one matrix product over the stacked rows
    r = (Rflat @ np.asarray(offset, dtype=float)).reshape(N, 3)
    w1r = cross_rows(ps.w1, r)
    R = ps.R if rotation is None else (Rflat @ np.asarray(rotation, dtype=float)).reshape(N, 3, 3)
    return PathSamples3D(
        s=ps.s,
        p=ps.p + r,
        dp=ps.dp + w1r,
        ddp=ps.ddp + cross_rows(ps.w2, r) + cross_rows(ps.w1, w1r),
        R=R,
        w1=ps.w1,
        w2=ps.w2,
    )
