"""A scenario's load-distribution-independent data: :class:`Problem` (:func:`assemble`,
:func:`build_problem`).

The payload-free :class:`~colift.problem.geometry.Geometry` with the panel wrench ``F₀``
of a payload applied (eq. 15), giving the joint-torque coefficients of eq. (21):

``τ_j = a_j s̈ + b_j ṡ² + c_j + r_j ṡ + d_jᵀ η``

where ``a, b, c`` include each robot's pseudo-inverse share ``J_iᵀ W⁺_i F₀`` and
``d_j`` maps the null-space coordinates ``η`` of the internal wrench ``F_int = B η``
to joint ``j``. Joint arrays are flat over all robots' joints, laid out by the
scenario's :class:`~colift.layout.RobotIndex` (``pb.index``).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..core.arrays import _cut
from ..core.dynamics import ArmDynamics, PathDynamics
from ..core.payload import Payload
from ..core.wrench import GraspMap, PanelWrench
from ..layout import RobotIndex
from ..robots.base import KindSamples
from ..scenario import Scenario
from .geometry import Geometry, build_geometry

__all__ = [
    "PayloadRows",
    "Problem",
    "assemble",
    "build_problem",
]


@dataclass(frozen=True)
class PayloadRows:
    """A further payload's share of eq. (21): its panel wrench ``F₀`` (about the point
    the grasp map takes moments about) and torque coefficients ``a, b, c`` (N, nq)."""

    payload: Payload
    wrench: PanelWrench
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray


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
    payload
        The payload ``wrench``, ``a``, ``b``, ``c`` are for (``None``: the nominal).
    others
        Every further payload the plan must hold (:attr:`Scenario.payloads
        <colift.scenario.Scenario.payloads>` after the nominal), each with its own
        ``F₀`` and ``a, b, c``; ``r`` and ``d`` do not depend on the payload (issue 19).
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
    payload: Payload | None = None
    others: tuple[PayloadRows, ...] = ()

    def payload_problems(self) -> tuple[Problem, ...]:
        """This problem seen for each payload in turn, the nominal (this one) first: the
        same geometry, rows and limits, each with its own ``F₀`` and ``a, b, c``."""
        if not self.others:
            return (self,)
        alone = dataclasses.replace(self, others=())
        return (alone,) + tuple(
            dataclasses.replace(alone, payload=o.payload, wrench=o.wrench, a=o.a, b=o.b, c=o.c)
            for o in self.others
        )

    # the geometry's parts, for convenience
    @property
    def index(self) -> RobotIndex:
        return self.geometry.index

    @property
    def s(self) -> np.ndarray:
        return self.geometry.s

    @property
    def path(self) -> Any:
        return self.geometry.path

    @property
    def joints(self) -> tuple[KindSamples, ...]:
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
    kind = sc.kind
    fw = kind.panel_wrench(sc, geom.path)
    a, b, c = _coefficients(geom, fw)
    others = []
    for p in sc.payloads[1:]:
        w = kind.panel_wrench(sc, geom.path, p)
        others.append(PayloadRows(p, w, *_coefficients(geom, w)))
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
        others=tuple(others),
    )


def _coefficients(geom: Geometry, fw: PanelWrench) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``a, b, c`` of eq. (21) with ``η = 0``: the arms' own terms plus each robot's
    pseudo-inverse share ``J_iᵀ W⁺_i F₀`` of the panel wrench, (N, nq) each."""
    JW = geom.jt_wpinv
    a = geom.m0 + np.einsum("njk,nk->nj", JW, fw.A0)
    b = geom.q0 + np.einsum("njk,nk->nj", JW, fw.B0)
    c = geom.g0 + np.einsum("njk,nk->nj", JW, fw.C0)
    return a, b, c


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
    for the check's points between its grid points). Kinds with a numeric IK then start
    it at each point from an interpolant of ``near``'s joint path instead of continuing
    it along the path from ``q_init``: the same branch and the same convergence test,
    and usually no Newton step (``RobotKind.sample``). Kinds with a closed-form IK ignore
    ``near``. (The continuous-time check builds only what it needs there:
    :func:`build_points`.)

    Raises
    ------
    UnreachablePoseError, SingularPoseError
        If a grasp pose cannot be realised.
    """
    return assemble(sc, build_geometry(sc, s, arms, near))
