"""``colift compare --smooth``: each strategy's smooth plan beside its time-optimal one
(issue 20), measured at a 1 kHz control rate on the plans' own motion."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..planning.plan import plan
from ..planning.result import PlanResult
from ..scenario import Scenario
from .export import sample_plan

__all__ = ["CONTROL_RATE", "SmoothRow", "smooth_compare", "time_optimal_of"]

#: the control rate the torque steps are measured at [Hz]
CONTROL_RATE = 1000.0


@dataclass(frozen=True)
class SmoothRow:
    """One strategy: status and T of the time-optimal and the smooth plan, the largest
    torque change in one control period as a percentage of the joint's limit (and the
    joint), and the largest ``|Δq̈/Δt|`` over one period [rad/s³]; ``None`` where a plan
    is not ``ok``."""

    strategy: str
    status: tuple[str, str]
    traversal_time: tuple[float | None, float | None]
    torque_step: tuple[float | None, float | None]
    step_joint: tuple[str | None, str | None]
    peak_jerk: tuple[float | None, float | None]


def time_optimal_of(sc: Scenario) -> Scenario:
    """``sc`` without its jerk and torque-rate limits and ``smooth_ends``."""
    rob = tuple(
        dataclasses.replace(r, jerk_limits=None, torque_rate_limits=None) for r in sc.robots
    )
    return dataclasses.replace(sc, robots=rob).with_planner(smooth_ends=False)


def _peaks(res: PlanResult) -> tuple[float | None, str | None, float | None]:
    if not res.ok:
        return None, None, None
    tr = sample_plan(res, CONTROL_RATE)
    whole = np.diff(tr.t) > 0.999 / CONTROL_RATE  # whole periods (not the last, shorter)
    U = np.concatenate([r.torque_limits for r in res.scenario.robots])
    tau = np.concatenate(list(tr.tau), axis=1)
    step = (np.abs(np.diff(tau, axis=0)) / U[None, :])[whole]
    qdd = np.concatenate(list(tr.qdd), axis=1)
    jerk = (np.abs(np.diff(qdd, axis=0)) / np.diff(tr.t)[:, None])[whole]
    j = int(np.argmax(step.max(axis=0)))
    return 100.0 * float(step.max()), res.scenario.index.labels[j], float(jerk.max())


def smooth_compare(
    sc: Scenario, strategies: tuple[str, ...] = ("none", "optimal")
) -> tuple[list[SmoothRow], dict[str, tuple[PlanResult, PlanResult]]]:
    """The rows, and each strategy's ``(time-optimal, smooth)`` plans."""
    plain = time_optimal_of(sc)
    rows, plans = [], {}
    for name in strategies:
        a, b = plan(plain, name), plan(sc, name)
        pa, pb = _peaks(a), _peaks(b)
        rows.append(
            SmoothRow(
                strategy=name,
                status=(a.status, b.status),
                traversal_time=(a.traversal_time, b.traversal_time),
                torque_step=(pa[0], pb[0]),
                step_joint=(pa[1], pb[1]),
                peak_jerk=(pa[2], pb[2]),
            )
        )
        plans[name] = (a, b)
    return rows, plans
