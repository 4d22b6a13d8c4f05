"""The panel frame's path ``T_o(s) ∈ SE(3)`` and its s-derivatives (design.md §8), and its
in-plane restriction (the paper's eq. 1, ``X_o(s) = (x, y, θ)``).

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

**The in-plane restriction.** A path built by :meth:`PanelPath.from_plane` keeps the
panel in the plane ``z = 0`` and turns it about the world ``z`` axis only: its waypoints
are ``(x, y, θ)``, stored as ``xyz = (x, y, 0)``, ``rpy = (0, 0, θ)``. On such a path
``x``, ``y`` and the angle ``θ`` itself are interpolated (:func:`sample_in_plane`, the
paper's eq. 1: a line, or a natural cubic spline per coordinate), and
:func:`sample_pose` of it is the embedding ``p = (x, y, 0)``, ``R = Rz(θ)``,
``ω = (0, 0, θ′)``, so every kind reads one path type with one meaning. Against the
general SE(3) rules on the same waypoints (tested): a ``line`` is the same motion to
round-off while it turns by less than π (beyond, the geodesic takes the short way and
the restriction the turn the waypoints spell out); a ``spline`` has the same positions,
but its θ is the natural spline (θ″ = 0 at both ends) where scipy's RotationSpline,
about a fixed axis, is the spline whose end rates are the end chords' slopes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Literal

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from ..errors import ScenarioError
from ..fields import given, shown, vector
from .pose import check_vector, cross_rows, rotation_from_rpy

__all__ = [
    "InPlaneSamples",
    "PanelPath",
    "PathKind",
    "PoseSamples",
    "attached",
    "sample_in_plane",
    "sample_pose",
]

PathKind = Literal["line", "spline"]
_KINDS = ("line", "spline")
#: A path whose waypoints all agree to this [m or rad] does not move.
MIN_PATH_MOVE = 1e-9


@dataclass(frozen=True)
class PanelPath:
    """A panel-frame path through waypoints ``(xyz, rpy)``.

    Attributes
    ----------
    kind
        ``"line"`` (exactly two waypoints: start, end) or ``"spline"`` (at least two).
    xyz, rpy
        Waypoint positions [m] and URDF roll-pitch-yaw [rad], shape (K, 3) as tuples.
    in_plane
        The in-plane restriction (:meth:`from_plane`): ``z``, roll and pitch are 0 and
        the yaw ``θ`` is interpolated as a number (the module's docstring).
    """

    kind: PathKind
    xyz: tuple[tuple[float, float, float], ...]
    rpy: tuple[tuple[float, float, float], ...]
    in_plane: bool = False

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
        if self.in_plane:
            _check_in_plane(self)
        else:
            _check_moves(xyz, rpy)

    @staticmethod
    def from_plane(kind: PathKind, waypoints: Sequence[Any]) -> PanelPath:
        """The in-plane path through poses ``(x, y, θ)`` [m, m, rad] as a file gives them
        (a line's are named ``path.start``/``path.end`` in errors)."""
        wps = shown(waypoints)  # as a file gives them, for the messages
        if kind == "line":
            if not isinstance(wps, list) or len(wps) != 2:
                raise ScenarioError("path.waypoints", f"a line has a start and an end, got {wps!r}")
            names = ["path.start", "path.end"]
        elif kind == "spline":
            if not isinstance(wps, list) or len(wps) < 2:
                raise ScenarioError("path.waypoints", f"expected at least 2 waypoints, got {wps!r}")
            names = [f"path.waypoints[{i}]" for i in range(len(wps))]
        else:
            raise ScenarioError("path.kind", f"must be 'line' or 'spline', got {kind!r}")
        pts = [vector(w, n, 3) for w, n in zip(wps, names, strict=True)]
        return PanelPath(
            kind,
            tuple((p[0], p[1], 0.0) for p in pts),
            tuple((0.0, 0.0, p[2]) for p in pts),
            in_plane=True,
        )

    @property
    def waypoints(self) -> tuple[tuple[float, float, float], ...]:
        """An in-plane path's waypoints ``(x, y, θ)``."""
        if not self.in_plane:
            raise ScenarioError("path", "is not an in-plane path: its poses are (xyz, rpy)")
        return tuple((p[0], p[1], a[2]) for p, a in zip(self.xyz, self.rpy, strict=True))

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
    ) -> PanelPath:
        """From TOML-like tables ``[{xyz = [...], rpy = [...]}, ...]``."""
        for k, w in enumerate(waypoints):
            if not isinstance(w, dict) or set(w) != {"xyz", "rpy"}:
                raise ScenarioError(f"path.waypoints[{k}]", f"expected {{xyz, rpy}}, got {w!r}")
        return PanelPath(
            kind=kind,
            xyz=tuple(tuple(w["xyz"]) for w in waypoints),  # type: ignore[misc]
            rpy=tuple(tuple(w["rpy"]) for w in waypoints),  # type: ignore[misc]
        )


def _check_moves(xyz: tuple[tuple[float, ...], ...], rpy: tuple[tuple[float, ...], ...]) -> None:
    """An SE(3) path moves if a waypoint's position or rotation differs from the first's."""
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


def _check_in_plane(path: PanelPath) -> None:
    """The restriction's invariants, and that its poses ``(x, y, θ)`` move (a full turn
    in place moves the panel)."""
    for k, (p, a) in enumerate(zip(path.xyz, path.rpy, strict=True)):
        if p[2] != 0.0 or a[0] != 0.0 or a[1] != 0.0:
            raise ScenarioError(
                f"path.waypoints[{k}]",
                f"an in-plane path has z = roll = pitch = 0, got xyz {given(p)}, rpy {given(a)}",
            )
    pts = path.waypoints
    move = max(abs(a - b) for p in pts[1:] for a, b in zip(p, pts[0], strict=True))
    if not move > MIN_PATH_MOVE:
        what = "start and end are" if path.kind == "line" else "all waypoints are"
        raise ScenarioError(
            "path",
            f"{what} the same pose {given(pts[0])} (they must differ by more than "
            f"{MIN_PATH_MOVE:g} m or rad): a path must move",
        )


def _frozen(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class PoseSamples:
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


def _splines(path: PanelPath) -> tuple[CubicSpline, RotationSpline, np.ndarray]:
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
    # scipy's series (_rotation_spline.py) has t²/12604 where the Taylor term is t²/1260;
    # below |φ| = 1e-4 the two differ by < 1e-11 of n2: kept, to equal scipy's rates
    n2 = np.where(big, (-2 * t + 3 * sn - t * cs) / t**5, -1 / 60 + t2 / 12604)

    def rate(v: np.ndarray) -> np.ndarray:  # φ × (φ × v) = φ (φ·v) − θ² v
        pv = np.einsum("ni,ni->n", phi, v)[:, None]
        return v - k1[:, None] * cross_rows(phi, v) + k2[:, None] * (phi * pv - t2[:, None] * v)

    cp = cross_rows(phi, dphi)
    dp = np.einsum("ni,ni->n", phi, dphi)[:, None]
    quadratic = n1[:, None] * cp + n2[:, None] * cross_rows(phi, cp)
    nonlinear = dp * quadratic + k2[:, None] * cross_rows(dphi, cp)
    return R, rate(dphi), rate(ddphi) + nonlinear


@dataclass(frozen=True)
class InPlaneSamples:
    """An in-plane path's ``X_o = (x, y, θ)`` and its s-derivatives on the grid, each
    (N, 3)."""

    s: np.ndarray
    X: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray


def sample_in_plane(path: PanelPath, s: np.ndarray) -> InPlaneSamples:
    """Evaluate an in-plane path at every ``s`` at once.

    ``line``: ``X(s) = start + s (end − start)``.
    ``spline``: natural cubic spline through the poses ``(x, y, θ)``, knots ``k / (K − 1)``.
    """
    s = np.asarray(s, dtype=float)
    wp = np.asarray(path.waypoints, dtype=float)
    if path.kind == "line":
        d = wp[1] - wp[0]
        X = wp[0] + s[:, None] * d
        dX = np.broadcast_to(d, X.shape).copy()
        ddX = np.zeros_like(X)
    else:
        knots = np.linspace(0.0, 1.0, len(wp))
        cs = CubicSpline(knots, wp, axis=0, bc_type="natural")
        X, dX, ddX = cs(s), cs(s, 1), cs(s, 2)
    return InPlaneSamples(s=s, X=X, dX=dX, ddX=ddX)


def _embedded(xs: InPlaneSamples) -> PoseSamples:
    """The SE(3) samples of an in-plane path: ``p = (x, y, 0)``, ``R = Rz(θ)``,
    ``ω′ = (0, 0, θ′)``, ``ω″ = (0, 0, θ″)``."""
    N = xs.X.shape[0]

    def lift(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # (x, y, θ) → (x, y, 0), (0, 0, θ)
        lin, ang = np.zeros((N, 3)), np.zeros((N, 3))
        lin[:, :2], ang[:, 2] = v[:, :2], v[:, 2]
        return lin, ang

    (p, _), (dp, w1), (ddp, w2) = lift(xs.X), lift(xs.dX), lift(xs.ddX)
    c, sn = np.cos(xs.X[:, 2]), np.sin(xs.X[:, 2])
    R = np.zeros((N, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -sn, sn, c, 1.0
    return PoseSamples(s=xs.s, p=p, dp=dp, ddp=ddp, R=R, w1=w1, w2=w2)


def sample_pose(path: PanelPath, s: np.ndarray) -> PoseSamples:
    """``T_o(s)``, ``p′``, ``p″``, ``ω′``, ``ω″`` at every ``s`` (shape (N,))."""
    s = np.asarray(s, dtype=float)
    if path.in_plane:
        return _embedded(sample_in_plane(path, s))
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
    return PoseSamples(s=s, p=p, dp=dp, ddp=ddp, R=R, w1=w1, w2=w2)


def attached(
    ps: PoseSamples, offset: np.ndarray, rotation: np.ndarray | None = None
) -> PoseSamples:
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
    return PoseSamples(
        s=ps.s,
        p=ps.p + r,
        dp=ps.dp + w1r,
        ddp=ps.ddp + cross_rows(ps.w2, r) + cross_rows(ps.w1, w1r),
        R=R,
        w1=ps.w1,
        w2=ps.w2,
    )
