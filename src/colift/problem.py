"""Everything about a scenario that does not depend on the load distribution.

Two layers:

- :class:`Geometry` (:func:`build_geometry`): the path samples, each robot's joint
  path, its payload-free arm dynamics (eq. 14) and the grasp map (``W``, ``W⁺``,
  ``B``), all mapped to joint space. Nothing in it depends on the panel's mass or
  inertia, so sweeps over the payload reuse it.
- :class:`Problem` (:func:`assemble`, :func:`build_problem`): the geometry with the
  panel wrench ``F₀`` of a payload applied (eq. 15), giving the joint-torque
  coefficients of eq. (21):

``τ_j = a_j s̈ + b_j ṡ² + c_j + r_j ṡ + d_jᵀ η``

where ``a, b, c`` include each robot's pseudo-inverse share ``J_iᵀ W⁺_i F₀`` and
``d_j`` maps the null-space coordinates ``η`` of the internal wrench ``F_int = B η``
to joint ``j``. Joint arrays are flat over all robots' joints, laid out by the
scenario's :class:`~colift.index.RobotIndex` (``pb.index``).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
import pinocchio as pin

from .dynamics import ArmDynamics, PathDynamics, make_arm, path_dynamics
from .grasp import (
    GraspAction,
    GraspMap,
    MatrixGraspAction,
    PanelWrench,
    grasp_map,
    grasp_matrix,
    grasp_offsets,
    grasp_pinv,
    panel_wrench,
)
from .index import RobotIndex
from .kinematics import JointPath, joint_path
from .path import PathSamples, grid, sample_path
from .scenario import Scenario

__all__ = [
    "Geometry",
    "Points",
    "Problem",
    "assemble",
    "build_geometry",
    "build_points",
    "build_problem",
    "points_of",
]


def _cut(obj: Any, idx: np.ndarray, N: int) -> Any:
    """``obj`` with every array whose first axis is the grid (length ``N``) sliced."""
    if isinstance(obj, np.ndarray):
        return obj[idx] if obj.ndim and obj.shape[0] == N else obj
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.replace(
            obj, **{f.name: _cut(getattr(obj, f.name), idx, N) for f in dataclasses.fields(obj)}
        )
    if isinstance(obj, tuple):
        return tuple(_cut(o, idx, N) for o in obj)
    return obj


@dataclass(frozen=True)
class Geometry:
    """The payload-free part of a problem on a grid of ``N`` points.

    Attributes
    ----------
    index
        Joint and wrench layout of the robots.
    s
        The grid, (N,).
    joints, dynamics, arms
        Per robot: joint path, eq. (14) coefficients without the panel, Pinocchio model.
    grasp
        ``W``, ``W⁺``, ``B``, ``P`` on the grid.
    m0, q0, g0, r0
        Arm-only torque coefficients ``M, Q, G, R`` (eq. 14), flat, (N, nq).
    jt_wpinv
        ``J_iᵀ W⁺_i`` stacked over robots, (N, nq, w): a panel wrench to joint torques.
    d
        ``J_iᵀ B_i`` stacked over robots, (N, nq, k): ``η`` to joint torques.
    """

    index: RobotIndex
    s: np.ndarray
    path: PathSamples
    joints: tuple[JointPath, ...]
    dynamics: tuple[PathDynamics, ...]
    arms: tuple[ArmDynamics, ...]
    grasp: GraspMap
    m0: np.ndarray
    q0: np.ndarray
    g0: np.ndarray
    r0: np.ndarray
    jt_wpinv: np.ndarray
    d: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def N(self) -> int:
        return int(self.s.shape[0])

    def take(self, idx: np.ndarray) -> Geometry:
        """The same geometry at a subset of its grid points ``idx``."""
        N = self.N
        return dataclasses.replace(
            self,
            **{
                f.name: _cut(getattr(self, f.name), idx, N)
                for f in dataclasses.fields(self)
                if f.name not in ("index", "arms", "timings")
            },
        )


def build_geometry(
    sc: Scenario,
    s: np.ndarray | None = None,
    arms: tuple[ArmDynamics, ...] | None = None,
    near: Geometry | None = None,
) -> Geometry:
    """Kinematics (eqs. 1–12), arm dynamics (13–14) and grasp map (16–20) on the grid.

    Uses the robots, the path and gravity of ``sc``; never its payload (``mass``,
    ``inertia``). ``s``, ``arms`` and ``near`` as in :func:`build_problem`.
    """
    if sc.spatial:
        return _spatial_geometry(sc, s, arms, near)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    s = grid(sc.grid_points) if s is None else np.asarray(s, dtype=float)
    idx = sc.index
    ps = sample_path(sc.path, s)
    joints = tuple(joint_path(rob, ps) for rob in sc.robots)
    t1 = time.perf_counter()
    timings["kinematics"] = t1 - t0
    if arms is None:
        arms = tuple(make_arm(rob, sc.gravity) for rob in sc.robots)
    return _assemble_geometry(idx, s, ps, joints, arms, grasp_map(sc.robots, ps), timings, t1)


def _assemble_geometry(
    idx: RobotIndex,
    s: np.ndarray,
    ps: Any,
    joints: tuple[Any, ...],
    arms: tuple[ArmDynamics, ...],
    gm: GraspMap,
    timings: dict[str, float],
    t1: float,
) -> Geometry:
    """Path dynamics and the joint-space maps ``J_iᵀ W⁺_i`` and ``d = J_iᵀ B_i`` of each
    robot (planar or spatial alike), and the :class:`Geometry` they make."""
    dyn = tuple(path_dynamics(arm, jp) for arm, jp in zip(arms, joints, strict=True))
    N = s.shape[0]
    jt_wpinv = np.empty((N, idx.nq, idx.w))
    d = np.empty((N, idx.nq, idx.k))
    for i, jp in enumerate(joints):
        JT = np.ascontiguousarray(np.swapaxes(jp.J, 1, 2))  # (N, n_i, w), contiguous for @
        jt_wpinv[:, idx.joints(i)] = JT @ gm.Wpinv[:, idx.wrench(i), :]
        d[:, idx.joints(i)] = JT @ gm.B[:, idx.wrench(i), :]
    timings["dynamics"] = time.perf_counter() - t1
    return Geometry(
        index=idx,
        s=s,
        path=ps,
        joints=tuple(joints),
        dynamics=dyn,
        arms=arms,
        grasp=gm,
        m0=idx.join([dy.M for dy in dyn]),
        q0=idx.join([dy.Q for dy in dyn]),
        g0=idx.join([dy.G for dy in dyn]),
        r0=idx.join([dy.R for dy in dyn]),
        jt_wpinv=jt_wpinv,
        d=d,
        timings=timings,
    )


#: the spatial IK is continued from ``q_init`` at ``s = 0`` in steps of at most this
#: much ``s``: points asked for anywhere (the continuous-time check, an export) are
#: reached along the path, so they lie on the same IK branch as the plan's grid
IK_MAX_STEP = 0.01


_QS = ("q", "dq", "ddq")


def _continuation_grid(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The sorted points ``aux`` from 0 that cover ``s`` in steps ≤ ``IK_MAX_STEP``, and
    the index in ``aux`` of every ``s``."""
    u = np.unique(np.concatenate([[0.0], s]))
    gaps = np.diff(u)
    fill = [
        u[k] + np.arange(1, m) / m * gaps[k]
        for k, m in enumerate(np.ceil(gaps / IK_MAX_STEP).astype(int))
        if m > 1
    ]
    aux = np.union1d(u, np.concatenate(fill)) if fill else u
    return aux, np.searchsorted(aux, s)


def _spatial_joints(
    sc: Scenario, s: np.ndarray | None, near: Geometry | None = None
) -> tuple[np.ndarray, Any, list[Any], tuple[Any, ...]]:
    """The grid, path samples, joint paths and arm models of spatial (URDF) robots: the
    numeric IK continued along the path from ``q_init``, or seeded from ``near`` (see
    :func:`build_problem`)."""
    from .errors import UnreachablePoseError
    from .spatial.ik import hermite_seeds, joint_path_spatial
    from .spatial.path import attached, sample_spatial_path

    s = grid(sc.grid_points) if s is None else np.asarray(s, dtype=float)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s)):
        raise ValueError("build_geometry: s must be a non-empty 1-D array of finite values")
    robots = sc.spatial_robots
    sarms = tuple(r.arm(sc.gravity) for r in robots)
    joints: list[Any] | None = None  # JointPath3D: q, dq, ddq, J as the planar JointPath
    if near is not None and len(near.joints) == len(robots):
        # seeds interpolated from near's joint path: on its branch, as the continuation
        # would be, provided no point is farther from near's grid than a continuation step
        # (all robots at once: the interpolation weights depend on the points only)
        q, dq, ddq = (np.concatenate([getattr(jp, f) for jp in near.joints], axis=1) for f in _QS)
        q_all, dist = hermite_seeds(near.s, q, dq, ddq, s)
        bounds = np.cumsum([0] + [jp.q.shape[1] for jp in near.joints])
        seeds = [q_all[:, a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        if dist.max() <= IK_MAX_STEP:
            ps = sample_spatial_path(sc.spatial_path, s)
            try:
                joints = [
                    joint_path_spatial(
                        arm,
                        attached(ps, rob.spec.grasp.translation, rob.spec.grasp.rotation),
                        seeds=q0,
                    )
                    for rob, arm, q0 in zip(robots, sarms, seeds, strict=True)
                ]
            except UnreachablePoseError:
                joints = None  # the continuation from q_init decides (and explains)
    if joints is None:
        aux, pick = _continuation_grid(s)
        whole = aux.shape[0] == s.shape[0] and np.array_equal(aux, s)
        ps_aux = sample_spatial_path(sc.spatial_path, aux)
        joints = []
        for rob, arm in zip(robots, sarms, strict=True):
            g = rob.spec.grasp
            jp = joint_path_spatial(arm, attached(ps_aux, g.translation, g.rotation))
            joints.append(jp if whole else _cut(jp, pick, aux.shape[0]))
        ps = ps_aux if whole else _cut(ps_aux, pick, aux.shape[0])
    return s, ps, joints, sarms


def _spatial_geometry(
    sc: Scenario,
    s: np.ndarray | None,
    arms: tuple[ArmDynamics, ...] | None,
    near: Geometry | None = None,
) -> Geometry:
    """:class:`Geometry` of spatial (URDF) robots (design.md §8): the joint paths
    (:func:`_spatial_joints`), RNEA path dynamics, the 6×6N grasp map."""
    from .spatial.grasp import grasp_map_spatial, grasp_offsets

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    s, ps, joints, sarms = _spatial_joints(sc, s, near)
    t1 = time.perf_counter()
    timings["kinematics"] = t1 - t0
    if arms is None:
        arms = tuple(
            ArmDynamics(model=a.model, pool=pin.ModelPool(a.model, 1), friction=a.friction.copy())
            for a in sarms
        )
    offsets = grasp_offsets(ps, sc.com, [r.grasp_xyz for r in sc.spatial_robots])
    gm = grasp_map_spatial(offsets)
    return _assemble_geometry(sc.index, s, ps, tuple(joints), arms, gm, timings, t1)


@dataclass(frozen=True)
class Problem:
    """The load-distribution-independent data of a scenario on its grid.

    Shapes: ``N`` grid points, ``nq = Σ n_i`` joints of all robots (``pb.index``
    gives each robot's slice), ``k = w(n − 1)`` internal wrench coordinates.

    Attributes
    ----------
    geometry
        The payload-free part (:class:`Geometry`); shared by :meth:`with_payload`.
    wrench
        The panel wrench ``F₀`` of the scenario's payload (eq. 15).
    a, b, c, r
        Torque coefficients with ``η = 0``, flat over joints, (N, nq).
    d
        Internal-wrench map, (N, nq, k).
    limits
        Torque limits, flat, (nq,) [N·m].
    """

    scenario: Scenario
    geometry: Geometry
    wrench: PanelWrench
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    r: np.ndarray
    d: np.ndarray
    limits: np.ndarray
    timings: dict[str, float] = field(default_factory=dict)
    #: per grid point, a factor ≤ 1 on every limit the planning rows use (refinement by
    #: tightening); ``None`` = the true limits
    row_scale: np.ndarray | None = None

    # the geometry's parts, for convenience
    @property
    def index(self) -> RobotIndex:
        return self.geometry.index

    @property
    def s(self) -> np.ndarray:
        return self.geometry.s

    @property
    def path(self) -> PathSamples:
        return self.geometry.path

    @property
    def joints(self) -> tuple[JointPath, ...]:
        return self.geometry.joints

    @property
    def dynamics(self) -> tuple[PathDynamics, ...]:
        return self.geometry.dynamics

    @property
    def arms(self) -> tuple[ArmDynamics, ...]:
        return self.geometry.arms

    @property
    def grasp(self) -> GraspMap:
        return self.geometry.grasp

    @property
    def N(self) -> int:
        return int(self.s.shape[0])

    @property
    def delta(self) -> np.ndarray:
        """Grid spacings ``Δ_k = s_{k+1} − s_k``, (N − 1,) [-]."""
        return np.diff(self.s)

    @property
    def has_friction(self) -> bool:
        return bool(np.any(self.r != 0.0))

    def robot(self, i: int, arr: np.ndarray) -> np.ndarray:
        """Robot ``i``'s columns of a flat joint array (…, nq)."""
        return arr[..., self.index.joints(i)]

    def with_payload(self, mass: float, inertia: float) -> Problem:
        """The same robots, path and grid carrying another panel [kg], [kg·m²].

        Reuses :attr:`geometry` (no kinematics, dynamics or grasp map is recomputed);
        only ``F₀`` and the torque coefficients it enters are. Equal to
        :func:`build_problem` of ``scenario.with_payload(mass, inertia)`` on this grid.
        """
        return dataclasses.replace(
            assemble(self.scenario.with_payload(mass, inertia), self.geometry),
            row_scale=self.row_scale,
        )

    def take(self, idx: np.ndarray) -> Problem:
        """The same problem at a subset of its grid points ``idx`` (every array sliced)."""
        N = self.N
        return dataclasses.replace(
            self,
            geometry=self.geometry.take(idx),
            row_scale=None if self.row_scale is None else self.row_scale[idx],
            **{
                f.name: _cut(getattr(self, f.name), idx, N)
                for f in dataclasses.fields(self)
                if f.name not in ("scenario", "geometry", "limits", "timings", "row_scale")
            },
        )


def assemble(sc: Scenario, geom: Geometry) -> Problem:
    """The payload of ``sc`` applied to a payload-free :class:`Geometry` (eqs. 15, 21).

    ``geom`` must come from a scenario with the same robots, path and gravity (only
    ``mass`` and ``inertia`` may differ).
    """
    t0 = time.perf_counter()
    if sc.spatial:
        from .spatial.panel import panel_wrench_spatial

        fw = panel_wrench_spatial(sc.panel, cast(Any, geom.path), sc.gravity)
    else:
        fw = panel_wrench(sc.mass, sc.inertia, sc.gravity, geom.path)
    JW = geom.jt_wpinv
    a = geom.m0 + np.einsum("njk,nk->nj", JW, fw.A0)
    b = geom.q0 + np.einsum("njk,nk->nj", JW, fw.B0)
    c = geom.g0 + np.einsum("njk,nk->nj", JW, fw.C0)
    timings = dict(geom.timings)
    timings["dynamics"] = timings.get("dynamics", 0.0) + time.perf_counter() - t0
    limits = np.array([v for rob in sc.robots for v in rob.torque_limits], dtype=float)
    return Problem(
        scenario=sc,
        geometry=geom,
        wrench=fw,
        a=a,
        b=b,
        c=c,
        r=geom.r0,
        d=geom.d,
        limits=limits,
        timings=timings,
    )


def build_problem(
    sc: Scenario,
    s: np.ndarray | None = None,
    arms: tuple[ArmDynamics, ...] | None = None,
    near: Geometry | None = None,
) -> Problem:
    """Kinematics (eqs. 1–12), dynamics (13–14) and grasp map (15–20) on the grid.

    ``s`` is the grid, strictly increasing from 0 to 1 (default: the scenario's
    uniform grid of ``grid_points``). A refined plan passes its non-uniform grid; the
    continuous-time check passes points between grid points. ``arms`` reuses the
    Pinocchio models of a problem of the same scenario (building them costs about 4 ms).

    ``near`` is the geometry of the same scenario on a grid around ``s`` (the plan's,
    for the check's points between its grid points). Spatial robots then start the IK
    at each point from the quintic Hermite interpolant of ``near``'s joint path
    (:func:`~colift.spatial.ik.hermite_seeds`) instead of continuing it from
    ``q_init``: the same branch and the same convergence test, and usually no Newton
    step. Where a point is farther than ``IK_MAX_STEP`` from ``near``'s grid, or the
    seeded IK fails, the continuation is used. Planar robots (closed-form IK) ignore
    ``near``. (The continuous-time check builds only what it needs there:
    :func:`build_points`.)

    Raises
    ------
    UnreachablePoseError, SingularPoseError
        If a grasp pose cannot be realised.
    """
    return assemble(sc, build_geometry(sc, s, arms, near))


@dataclass(frozen=True)
class Points:
    """What the motion needs at path points that need not be grid nodes (shapes: M points).

    The exact kinematics of every robot (``joints``), the grasp map as an action on
    wrenches (``grasp``: ``W F`` and ``W⁺ v``; spatial robots in closed form from the
    grasp offsets, :class:`~colift.spatial.grasp.SpatialGraspAction`) and the panel
    wrench; no dynamics coefficients and no null basis: the torques are found there by
    inverse dynamics of the actual motion (:func:`colift.continuous.motion_at`).
    """

    index: RobotIndex
    s: np.ndarray
    joints: tuple[Any, ...]
    arms: tuple[ArmDynamics, ...]
    grasp: GraspAction
    wrench: PanelWrench

    @property
    def W(self) -> np.ndarray:
        """``W`` (M, w, w·n)."""
        return self.grasp.W

    @property
    def Wpinv(self) -> np.ndarray:
        """``W⁺`` (M, w·n, w)."""
        return self.grasp.Wpinv


def points_of(pb: Problem, idx: np.ndarray | None = None) -> Points:
    """The :class:`Points` of a problem's grid nodes (all, or ``idx``)."""
    pts = Points(
        index=pb.index,
        s=pb.s,
        joints=pb.joints,
        arms=pb.arms,
        grasp=MatrixGraspAction(pb.grasp.W, pb.grasp.Wpinv),
        wrench=pb.wrench,
    )
    if idx is None:
        return pts
    N = pb.N
    return dataclasses.replace(
        pts,
        **{
            f.name: _cut(getattr(pts, f.name), idx, N)
            for f in dataclasses.fields(pts)
            if f.name not in ("index", "arms")
        },
    )


def build_points(pb: Problem, s: np.ndarray) -> Points:
    """:class:`Points` of the scenario of ``pb`` at path points ``s`` (M,), between its
    grid nodes (the continuous-time check, an export at controller rate).

    Planar robots: closed-form IK at ``s``. Spatial robots: the numeric IK of
    :func:`build_problem` at ``s``, seeded from the grid's joint path (``near``).
    """
    sc = pb.scenario
    s = np.asarray(s, dtype=float)
    if sc.spatial:
        from .spatial.grasp import SpatialGraspAction
        from .spatial.grasp import grasp_offsets as offsets_3d
        from .spatial.panel import panel_wrench_spatial

        s, ps3, joints3, _ = _spatial_joints(sc, s, near=pb.geometry)
        offsets = offsets_3d(ps3, sc.com, [r.grasp_xyz for r in sc.spatial_robots])
        return Points(
            index=pb.index,
            s=s,
            joints=tuple(joints3),
            arms=pb.arms,
            grasp=SpatialGraspAction(offsets),
            wrench=panel_wrench_spatial(sc.panel, ps3, sc.gravity),
        )
    ps = sample_path(sc.path, s)
    joints = tuple(joint_path(rob, ps) for rob in sc.robots)
    r = grasp_offsets(np.array([rob.grasp for rob in sc.robots], dtype=float), ps.X[:, 2])
    W = grasp_matrix(r)
    return Points(
        index=pb.index,
        s=s,
        joints=joints,
        arms=pb.arms,
        grasp=MatrixGraspAction(W, grasp_pinv(W)),
        wrench=panel_wrench(sc.mass, sc.inertia, sc.gravity, ps),
    )
