"""The memory a plan will need, estimated before it starts, against a stated budget.

A plan's peak memory grows linearly with its grid: every grid point holds the joint
path, the dynamics, the rows of eq. (21), the strategy's wrench and the check's
samples, for every robot, joint and payload. Measured with
``benchmarks/bench_memory.py`` (the plan as ``colift plan SCENARIO --grid N --strategy
S --output r.json`` makes it: the plan with its continuous-time check and refinement,
the result document and its JSON text), as the growth of the peak resident memory
(``ru_maxrss``) from 2 001 to 16 001 grid points, in kB per grid point, and the growth
of the peak that ``tracemalloc`` traces (numpy and Python objects only: it misses the
allocator's overhead and what Pinocchio and the compiled passes allocate, so it is
lower)::

    scenario         robots joints   none: resident traced   optimal: resident traced
    paper              2      6           15.0     11.6              15.8     12.1
    trio               3      9           21.0     16.8              25.6     17.5
    ur5-pair           2     12           25.3     18.4              32.3     23.6
    ur10-trio          3     18           34.9     26.8              38.5     32.1
    paper-uncertain    2      6           20.8     20.6              22.1     20.9

The model (:func:`estimate_bytes`) is the least-squares fit of the resident growth to
``a + b·joints`` for each strategy (:data:`PER_POINT`), plus :data:`PER_PAYLOAD` per
joint for each payload beyond the first (from ``paper-uncertain`` against ``paper``,
with ``none``), times the grid, plus :data:`BASE`. It is within 9 % below and 17 %
above each measurement (the most above: ``paper`` with ``optimal``; the 9 payloads of
``paper-uncertain``: 2 % and 10 % above). ``fuzzy``, which plans ``none`` first, is
costed as ``optimal``. A tester measured ``colift plan ur5-pair --grid 200001`` at 4.8 GB peak
resident memory before this check existed; the model gives 5.2 GB there.

``colift compare`` keeps every strategy's result, not their JSON documents: it is
costed as its largest plan (measured at 2 001 and 16 001 points: 8.5 kB per point on
``paper``, 25.0 kB on ``ur5-pair``, against the model's 18.4 and 29.4 kB of their
largest plan). ``colift report`` keeps every result document too: it is costed as the
sum over its strategies (its figures and animations are not counted). ``fuzzy``
was measured at 19.6 kB per point on ``paper`` and 29.6 kB on ``ur5-pair`` (the model:
18.4 and 29.4 kB). A refinement that inserts grid
points may grow the grid up to 4x (``REFINE_GROWTH``); the estimate is for the grid as
given (the default refinement tightens the limits and keeps the grid).
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence

from ..errors import ScenarioError
from ..scenario import Scenario
from .smooth import needs_smooth

__all__ = [
    "BASE",
    "BUDGET_ENV",
    "MEMORY_BUDGET",
    "PER_PAYLOAD",
    "PER_POINT",
    "SMOOTH_PER_JOINT",
    "check_memory",
    "estimate_bytes",
    "memory_budget",
]

#: the default budget for one command's plans [bytes]: 4 GB
MEMORY_BUDGET = 4_000_000_000
#: the environment variable that overrides it: bytes, or a number with k, M, G or T
BUDGET_ENV = "COLIFT_MEMORY_BUDGET"
#: resident memory before planning starts (interpreter, numpy, scipy, Pinocchio and
#: the scenario: the whole process measured at 143–151 MB at 201 points) [bytes]
BASE = 150_000_000
#: ``(a, b)`` of the per-point cost ``a + b·joints`` [bytes per grid point], per strategy
PER_POINT: dict[str, tuple[float, float]] = {
    "none": (5_673.0, 1_632.0),
    "optimal": (7_459.0, 1_827.0),
}
#: the cost of each payload beyond the first, per joint [bytes per grid point]
PER_PAYLOAD = 122.0
#: a smooth plan's extra cost (its sequential LP: the rows, the banded Newton matrix and
#: its products), per joint [bytes per grid point], per strategy: measured as the growth
#: of the peak resident memory of ``plan()`` on `paper` (6 joints; jerk 200 rad/s³,
#: torque rate 2500 N·m/s, smooth ends) from 2001 to 4001 points, 63 kB (none) and
#: 184 kB (optimal) per point, and on `ur5-pair-smooth` (12 joints) from 1001 to 2001,
#: 102 and 380 kB, less :data:`PER_POINT`'s share: 8.0 / 6.4 and 28 / 29 kB per joint
SMOOTH_PER_JOINT: dict[str, float] = {"none": 8_000.0, "optimal": 29_000.0}

_UNITS = {"": 1, "k": 10**3, "m": 10**6, "g": 10**9, "t": 10**12}


def memory_budget() -> int:
    """The budget [bytes]: ``COLIFT_MEMORY_BUDGET`` if set (``8G``, ``500M``,
    ``4000000000``), else :data:`MEMORY_BUDGET`."""
    text = os.environ.get(BUDGET_ENV, "").strip()
    if not text:
        return MEMORY_BUDGET
    m = re.fullmatch(r"(\d+(?:\.\d*)?|\.\d+)\s*([kKmMgGtT]?)[bB]?", text)
    if m is None or float(m[1]) <= 0:
        raise ScenarioError(
            BUDGET_ENV, f"expected a positive number of bytes such as 8G or 500M, got {text!r}"
        )
    return int(float(m[1]) * _UNITS[m[2].lower()])


def estimate_bytes(sc: Scenario, strategy: str) -> int:
    """The peak resident memory of a plan of ``sc`` with ``strategy`` [bytes]."""
    a, b = PER_POINT.get(strategy, PER_POINT["optimal"])
    nq = sc.index.nq
    if needs_smooth(sc):
        b += SMOOTH_PER_JOINT.get(strategy, SMOOTH_PER_JOINT["optimal"])
    return int(BASE + sc.grid_points * (a + b * nq + PER_PAYLOAD * (len(sc.payloads) - 1) * nq))


def _gb(n: float) -> str:
    return f"{n / 1e9:.1f} GB"


def check_memory(sc: Scenario, strategies: Sequence[str], together: bool = False) -> None:
    """Refuse, before any work, plans of ``sc`` that would need more than the budget:
    the largest plan of ``strategies`` (``compare``, which keeps only the results), or
    with ``together`` their sum (``report``, which keeps every result document)."""
    each = [estimate_bytes(sc, s) - BASE for s in strategies]
    need = BASE + (sum(each) if together else max(each))
    budget = memory_budget()
    if need <= budget:
        return
    per_point = (need - BASE) / sc.grid_points
    fits = max(int((budget - BASE) / per_point), 0)
    what = ", ".join(strategies)
    source = f"{BUDGET_ENV}={os.environ[BUDGET_ENV]}" if os.environ.get(BUDGET_ENV) else "default"
    raise ScenarioError(
        "grid.points",
        f"{sc.grid_points} points: planning {sc.name!r} ({len(sc.robots)} robots, "
        f"{sc.index.nq} joints; {what}) needs about {_gb(need)}, more than the memory "
        f"budget of {_gb(budget)} ({source}; set {BUDGET_ENV} to change it); at most "
        f"{fits} points fit",
    )
