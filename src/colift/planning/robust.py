"""The plan checked for every payload it must hold (issue 19, docs/methods.md).

One motion ``s(t)`` and one internal wrench ``F_int(s)`` serve every payload; payload
``p``'s grasp wrenches are ``W⁺F₀(p) + F_int`` and its torques follow from its own rows
at the nodes and from inverse dynamics of the actual motion between them. A row of the
``k``-th payload is labelled ``"<row> [payload k]"`` (the nominal's as before).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..problem.boxes import payload_label
from ..problem.points import Points
from ..problem.problem import Problem
from ..problem.torques import recompute_torques_many
from .continuous import RowRatios, check_rows_many, row_ratios
from .result import PlanResult

__all__ = [
    "PayloadPeak",
    "check_payloads",
    "node_ratios",
    "payload_peaks",
    "payload_torque_use",
]


def _labelled(rr: RowRatios, k: int) -> RowRatios:
    return RowRatios(s=rr.s, ratio=rr.ratio, labels=tuple(payload_label(x, k) for x in rr.labels))


def _along(p: Problem, res: PlanResult) -> tuple[np.ndarray, np.ndarray]:
    """Payload ``p``'s node torques and grasp wrenches along ``res`` (robot-major)."""
    return _along_all((p,), res)[0]


def _along_all(
    problems: tuple[Problem, ...], res: PlanResult
) -> list[tuple[np.ndarray, np.ndarray]]:
    """:func:`_along` of each payload's problem (what they share formed once)."""
    u = np.append(res.sddot, res.sddot_end)
    others = [p for p in problems if p.payload is not None]
    got = iter(recompute_torques_many(others, u, res.sdot**2, res.eta) if others else ())
    out = []
    for p in problems:
        if p.payload is None:  # the plan's own payload: its arrays as they are
            out.append((res.torques, res.wrenches))
        else:
            tau, F = next(got)
            out.append((p.index.robot_major(tau), p.index.wrench_robot_major(F)))
    return out


def node_ratios(pb: Problem, res: PlanResult, limits: bool) -> list[RowRatios]:
    """Every row's ratio at the grid points, per payload (the nominal first)."""
    out = []
    problems = pb.payload_problems()
    for k, (p, (tau, F)) in enumerate(zip(problems, _along_all(problems, res), strict=True)):
        rr = row_ratios(p, res.s, tau, F, res.internal, res.qd, res.qdd, limits)
        out.append(_labelled(rr, k))
    return out


def check_payloads(
    pb: Problem,
    res: PlanResult,
    aux: dict[str, Any],
    samples: int,
    tol: float,
    cache: dict[bytes, Points],
) -> tuple[np.ndarray, RowRatios, list[RowRatios]]:
    """The continuous-time check (:func:`~colift.planning.continuous.check_rows`) for
    every payload: the worst ratio per interval over all of them (N − 1,), the rows of
    the payload that comes nearest a limit, and every payload's rows. The sample
    points' kinematics (``cache``) and the arms' own torques there are shared by every
    payload; only the panel's wrench differs; the search for peaks between the samples
    runs for every payload at once (:func:`~colift.planning.continuous.check_rows_many`)."""
    memo: dict[Any, list[np.ndarray]] = {}
    problems = pb.payload_problems()
    got = check_rows_many(
        [(p, *a) for p, a in zip(problems, _along_all(problems, res), strict=True)],
        res.sddot,
        aux["x"],
        aux["F_int"],
        aux["F_int_end"],
        samples,
        tol,
        cache,
        aux["limits"],
        memo,
    )
    worst = np.zeros(pb.N - 1)
    every = []
    for k, (w, rr) in enumerate(got):
        worst = np.maximum(worst, w)
        every.append(_labelled(rr, k))
    top = max(every, key=lambda rr: float(rr.ratio.max(initial=0.0)))
    return worst, top, every


def payload_torque_use(pb: Problem, u: np.ndarray, x: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """``|τ_p|/U`` of every payload ``p`` at the grid points of a plan with ``s̈`` ``u``
    (N,), ``ṡ²`` ``x`` (N,) and null-space coordinates ``eta`` (N, k): each payload's
    own rows of eq. (21) with the plan's one internal wrench, the nominal first;
    (payloads, N, nq) flat over joints (``pb.index``)."""
    problems = pb.payload_problems()
    along = recompute_torques_many(problems, u, x, eta)
    return np.stack(
        [np.abs(tau) / p.limits[None, :] for p, (tau, _) in zip(problems, along, strict=True)]
    )


@dataclass(frozen=True)
class PayloadPeak:
    """How near one payload comes to the limits along a plan.

    ``grid``: the largest torque ``|τ|/U`` at the grid points; ``check``: the largest
    ratio of any row the continuous-time check evaluated (``None`` without it);
    ``binding``: the row of that ratio (the grid's torque row without the check).
    """

    payload: Any
    grid: float
    check: float | None
    binding: str

    def as_dict(self) -> dict[str, Any]:
        return {
            **self.payload.as_dict(),
            "peak_torque_use_grid": self.grid,
            "peak_ratio_check": self.check,
            "binding": self.binding,
        }


def payload_peaks(
    pb: Problem, res: PlanResult, every: list[RowRatios] | None
) -> tuple[PayloadPeak, ...]:
    """Each payload's peaks along ``res`` (``every``: its check's rows, if it ran: their
    first ``N`` rows and ``nq`` columns are the torque use at the grid points, the same
    numbers, not formed again)."""
    out = []
    problems = pb.payload_problems()
    along = _along_all(problems, res) if every is None else [None] * len(problems)
    for k, (p, a) in enumerate(zip(problems, along, strict=True)):
        if a is None:
            use = every[k].ratio[: p.N, : p.index.nq]  # type: ignore[index]
        else:
            use = np.abs(p.index.join(list(a[0]))) / p.limits[None, :]
        j = int(np.argmax(use.max(axis=0)))
        binding, chk = payload_label(p.index.labels[j], k), None
        if every is not None:
            rr = every[k]
            r, c = np.unravel_index(int(np.argmax(rr.ratio)), rr.ratio.shape)
            chk, binding = float(rr.ratio[r, c]), rr.labels[c]
        nominal = p.payload or pb.scenario.kind.nominal(pb.scenario)
        out.append(PayloadPeak(nominal, float(use.max()), chk, binding))
    return tuple(out)


def with_peaks(pb: Problem, res: PlanResult, every: list[RowRatios] | None) -> PlanResult:
    """``res`` with its payloads' peaks (only where the plan holds more than one)."""
    if not pb.others:
        return res
    return replace(res, payloads=payload_peaks(pb, res, every))
