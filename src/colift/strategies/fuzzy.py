"""Strategy ``fuzzy``: the paper's fuzzy-logic load distribution (§4.2–4.4, Fig. 5, 8).

The algorithm of §4.4, vectorised over the grid (each ``s`` iterates on its own):

- Steps 4–6: ``F₀``, ``F = W⁺F₀ + (I − W⁺W)ζ`` and eq. (21) with ``ζ = 0``.
- Step 7: each robot's MVC (eq. 24) under the current ``ζ``; ``e = ṡ₁max − ṡ₂max``.
- Step 8: where ``|e| ≤ tol`` the point is done.
- Steps 9–11: static rule ``ζ_s = FIS(e, P1y − P2y)``, velocity rule
  ``Δζ = FIS(de/ds, e)``; ``ζ = ζ_s + Σ Δζ`` (max–min inference, centroid).
- Step 12: rebuild eq. (21) with the new ``ζ`` and go to step 7, up to ``max_iter``.

The paper numbers ζ as the 12-vector ``(f1x f1y f1z n1x n1y n1z f2x … n2z)``; the
robots' kind maps its elements onto its own wrench vector (``RobotKind.fuzzy_columns``;
ζ1 = ``f1x`` and ζ7 = ``f2x`` always) and says which way is up
(``RobotKind.altitude``). What the paper leaves open is a named parameter of
:class:`FuzzyParams`. Static holdability (design.md §5) is enforced by scaling ζ back
towards 0 wherever it would leave less than ``hold_margin`` of any torque limit free at
rest; where not even ζ = 0 holds the
panel (the pseudo-inverse split cannot), ζ is projected onto the holdable set instead
(:func:`project_holdable`; ``hold_projected`` marks those points).

The method is the paper's two-robot method (``e = ṡ₁max − ṡ₂max``, the altitude
difference ``P1y − P2y``, the ζ1/ζ7 tables): for any other number of robots
:meth:`FuzzyStrategy.distribute` raises a one-line :class:`StrategyError`.

Every per-robot MVC of the iteration is :func:`colift.problem.mvc.robot_mvcs` of the
nominal panel (a plan of a payload set takes its ζ from the nominal panel; holdability
and the profile hold every payload): with viscous friction, each robot's rows are
linearised at its own frictionless MVC (the planner's conservative treatment). The
"before" curves (``mvc_before``) are those of the ``none`` plan.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import StrategyError
from ..problem.boxes import torque_box
from ..problem.mvc import robot_mvcs
from ..problem.problem import Problem
from ..scenario import FuzzyParams
from ..topp.rows import BoxRows
from .base import Distribution, FixedEta, Reference, Strategy
from .fuzzy_engine import infer_all
from .fuzzy_rules import TABLES

__all__ = ["FuzzyParams", "FuzzyStrategy", "holdable_scale", "project_holdable"]


#: elements whose tables are the paper's (Fig. 8); the others are colift's variant
PAPER_ELEMENTS = (1, 7)


def holdable_scale(box: BoxRows, eta: np.ndarray, margin: float) -> np.ndarray:
    """Largest ``λ ∈ [0, 1]`` per point with ``|τ_rest(λη)| ≤ (1 − margin) U``.

    ``τ_rest = c + λ d·η`` is linear in ``λ``, so each joint admits an interval of
    ``λ`` and the holdable ones form their intersection with ``[0, 1]``; the largest is
    returned (when ``λ = 0`` is holdable this keeps the whole segment from 0 holdable).
    Where no ``λ`` keeps the margin, the margin is dropped there (plain holdability);
    where no ``λ`` in ``[0, 1]`` holds the panel at all, 0 is returned and the plan will
    say so.
    """
    c = box.C  # (N, m): torques at rest with η = 0
    d = np.einsum("nmk,nk->nm", box.D, eta)
    U = box.rad0

    def feasible(bound: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with np.errstate(divide="ignore", invalid="ignore"):
            a, b = (-bound - c) / d, (bound - c) / d
        flat = d == 0  # λ does not matter for this joint: holdable iff |c| <= bound
        lo = np.where(flat, np.where(np.abs(c) <= bound, -np.inf, np.inf), np.minimum(a, b))
        hi = np.where(flat, np.where(np.abs(c) <= bound, np.inf, -np.inf), np.maximum(a, b))
        lam_lo = np.maximum(lo.max(axis=1), 0.0)
        lam_hi = np.minimum(hi.min(axis=1), 1.0)
        return lam_lo <= lam_hi, lam_hi

    ok_m, lam_m = feasible((1.0 - margin) * U)
    ok_0, lam_0 = feasible(U)
    return np.where(ok_m, lam_m, np.where(ok_0, lam_0, 0.0))


def project_holdable(
    box: BoxRows, eta: np.ndarray, margin: float, points: np.ndarray | None = None
) -> np.ndarray:
    """The η nearest to ``eta`` (per point) that holds the panel at rest.

    For points where no scaling of the rule output towards 0 is holdable (the
    pseudo-inverse split itself cannot hold the panel there): ``argmin ‖η − η₀‖``
    subject to ``|c + D η| ≤ (1 − margin) U``, a small QP (daqp), and without the margin
    if that is empty. Only ``points`` (indices; default all) are solved; points where
    both are empty keep ``eta``, and the plan then says so.
    """
    import daqp

    out = eta.copy()
    k = eta.shape[1]
    H = np.eye(k)
    for i in range(eta.shape[0]) if points is None else points:
        A = np.ascontiguousarray(box.D[i])
        sense = np.zeros(A.shape[0], dtype=np.int32)
        for bound in ((1.0 - margin) * box.rad0[i], box.rad0[i]):
            bu = np.ascontiguousarray(bound - box.C[i])
            bl = np.ascontiguousarray(-bound - box.C[i])
            sol, _, flag, _ = daqp.solve(H, -eta[i], A, bu, bl, sense)
            if flag >= 1:
                out[i] = sol
                break
    return out


def _holds(box: BoxRows, eta: np.ndarray) -> np.ndarray:
    """Whether ``η`` holds the panel at rest at each point, (N,) bool."""
    tau = box.C + np.einsum("nmk,nk->nm", box.D, eta)
    return np.all(np.abs(tau) <= box.rad0 * (1 + 1e-12), axis=1)


class FuzzyStrategy(Strategy):
    """The paper's Mamdani load distribution, faithful to Fig. 8 (two robots only)."""

    name = "fuzzy"
    needs_reference = True

    @classmethod
    def supports(cls, n_robots: int) -> bool:
        return n_robots == 2

    def __init__(self, params: FuzzyParams | None = None) -> None:
        self.params = params

    def distribute(self, pb: Problem, ref: Reference | None = None) -> Distribution:
        """Steps 4–12 of §4.4 on ``pb``; ``ref`` is the ``none`` plan on the same problem.

        Raises
        ------
        StrategyError
            For a number of robots other than two, or rule tables that do not exist.
        """
        p = self.params or pb.scenario.fuzzy
        columns = _checked(pb, p)
        if ref is None:
            raise StrategyError("strategy: fuzzy needs the reference none plan (ref)")
        box = torque_box(pb)  # frictionless, for the holdability at rest
        sc_ = _scales(pb, p, ref)
        st = _start(pb, p, sc_)
        for _ in range(p.max_iter):
            if st.done.all():
                break
            _iterate(pb, p, box, columns, sc_, st)
        out = _extras(p, sc_, st, ref)
        return FixedEta(strategy=self.name, values=st.eta, extras=out)


def _checked(pb: Problem, p: FuzzyParams) -> tuple[int, ...]:
    """The columns of ``F`` the rules drive; :class:`StrategyError` where the paper's
    method does not apply."""
    if pb.index.n != 2:
        raise StrategyError(
            f"strategy: fuzzy is the paper's two-robot method (its rules compare robot "
            f"1's MVC with robot 2's), this scenario has {pb.index.n} robots: use none or "
            "optimal"
        )
    for el in p.elements:
        if el not in TABLES:
            raise StrategyError(
                f"fuzzy.elements: rule tables exist for ζ1, ζ7 (the "
                f"paper's) and ζ2, ζ8 (colift's vertical variant), "
                f"got {el}"
            )
    return pb.scenario.kind.fuzzy_columns(p.elements)


@dataclass(frozen=True)
class _Scales:
    """The units of the rules' inputs and output (:class:`FuzzyParams`), and the
    normalised altitude difference ``P1 − P2`` against gravity (N,)."""

    position: float
    e: float
    de: float
    zeta: float
    dp: np.ndarray


def _scales(pb: Problem, p: FuzzyParams, ref: Reference) -> _Scales:
    sc = pb.scenario
    kind = sc.kind
    pos_scale = p.position_scale or kind.grasp_separation(sc)
    alt = [kind.altitude(jp) for jp in pb.joints]
    # the reference: the `none` plan (its MVCs are the "before" curves, Fig. 3)
    e_scale = p.e_scale or float(np.mean(ref.mvc_common))
    return _Scales(
        position=pos_scale,
        e=e_scale,
        de=p.de_scale or e_scale,
        zeta=p.zeta_scale or sc.mass * sc.gravity,
        dp=(alt[0] - alt[1]) / pos_scale,
    )


@dataclass
class _State:
    """Every point's iterate of steps 7–12, (N, …)."""

    zeta: np.ndarray  # (N, w·2) the internal-force parameter ζ
    vel_acc: np.ndarray  # (N, elements) the velocity rule's accumulated Δζ
    e: np.ndarray  # ṡ₁max − ṡ₂max under the current ζ
    e_before: np.ndarray
    iters: np.ndarray
    done: np.ndarray
    lam: np.ndarray  # the holdability scale applied
    projected: np.ndarray
    eta: np.ndarray


def _start(pb: Problem, p: FuzzyParams, sc_: _Scales) -> _State:
    N = pb.N
    B = pb.grasp.B  # (N, w·2, k): η = Bᵀ ζ gives B η = (I − W⁺W) ζ
    mvc0 = robot_mvcs(pb.payload_problems()[0], None, pb.scenario.planner.mvc_cap)
    e = mvc0[0] - mvc0[1]
    return _State(
        zeta=np.zeros((N, B.shape[1])),
        vel_acc=np.zeros((N, len(p.elements))),
        e=e,
        e_before=e.copy(),
        iters=np.zeros(N, dtype=int),
        done=np.abs(e) <= p.tol * sc_.e,
        lam=np.ones(N),
        projected=np.zeros(N, dtype=bool),
        eta=np.zeros((N, B.shape[2])),
    )


def _iterate(
    pb: Problem,
    p: FuzzyParams,
    box: BoxRows,
    columns: tuple[int, ...],
    sc_: _Scales,
    st: _State,
) -> None:
    """Steps 9–12 once at every point not yet done: the rules, holdability, new MVCs."""
    B = pb.grasp.B
    active = ~st.done
    en = st.e / sc_.e
    den = np.gradient(st.e, pb.s) / sc_.de
    new = st.zeta.copy()
    # rows: e, columns: position difference / rows: de/ds, columns: e
    z_static = infer_all([TABLES[el][0] for el in p.elements], en, sc_.dp)
    z_delta = infer_all([TABLES[el][1] for el in p.elements], den, en)
    for j, col in enumerate(columns):
        z_s, dz = z_static[j], z_delta[j]
        acc = st.vel_acc[:, j] + dz if p.accumulate == "sum" else dz
        acc = np.clip(acc, -p.velocity_clip, p.velocity_clip)
        st.vel_acc[:, j] = np.where(active, acc, st.vel_acc[:, j])
        new[:, col] = np.where(active, (z_s + st.vel_acc[:, j]) * sc_.zeta, st.zeta[:, col])
    eta_new = np.einsum("nij,ni->nj", B, new)
    lam_new = holdable_scale(box, eta_new, p.hold_margin)
    new = new * lam_new[:, None]
    stuck = np.flatnonzero(active & ~_holds(box, eta_new * lam_new[:, None]))
    if stuck.size:  # not even ζ = 0 holds the panel here: project instead
        eta_p = project_holdable(box, eta_new, p.hold_margin, stuck)
        new[stuck] = np.einsum("nij,nj->ni", B[stuck], eta_p[stuck])
    st.projected[stuck] = True  # at some iteration
    st.zeta = np.where(active[:, None], new, st.zeta)
    st.lam = np.where(active, lam_new, st.lam)
    st.eta = np.einsum("nij,ni->nj", B, st.zeta)
    st.iters += active
    mvc = robot_mvcs(pb.payload_problems()[0], st.eta, pb.scenario.planner.mvc_cap)
    st.e = np.where(active, mvc[0] - mvc[1], st.e)
    st.done |= np.abs(st.e) <= p.tol * sc_.e


def _extras(p: FuzzyParams, sc_: _Scales, st: _State, ref: Reference) -> dict[str, object]:
    """What the strategy reports (``strategy_data`` of the result)."""
    e_after = st.e  # every point's e was last evaluated under its final η
    variant = (
        "paper"
        if set(p.elements) <= set(PAPER_ELEMENTS)
        else "vertical: colift's ζ2/ζ8 tables, not the paper's"
    )
    return {
        "params": {
            **dataclasses.asdict(p),
            "position_scale_used": sc_.position,
            "e_scale_used": sc_.e,
            "de_scale_used": sc_.de,
            "zeta_scale_used": sc_.zeta,
        },
        "zeta": st.zeta,
        "zeta_elements_driven": list(p.elements),
        "variant": variant,
        "e_before": st.e_before,
        "e_after": e_after,
        "iterations": st.iters,
        "stopped_by": np.where(
            np.abs(e_after) <= p.tol * sc_.e, "tolerance", "iteration_cap"
        ).tolist(),
        "hold_scale": st.lam,
        "hold_projected": st.projected,
        "mvc_before": {"common": ref.mvc_common, "robots": ref.mvc_robots},
        "traversal_time_none": ref.traversal_time,
        "mean_abs_e_before": float(np.mean(np.abs(st.e_before))),
        "mean_abs_e_after": float(np.mean(np.abs(e_after))),
    }
