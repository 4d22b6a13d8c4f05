"""What a plan's arrays say about themselves: steps between grid points and crawling.

Pure numpy on arrays (no matplotlib): :func:`find_steps` is called by ``plan()`` (via
:func:`step_warnings`) and by the figures (via
:func:`colift.results.steps.doc_steps`), so the warnings and the marks in the figures
are the same steps; :func:`_crawl_warning` flags a profile that nearly stops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "STEP_FRACTION",
    "Step",
    "find_steps",
    "limit_checks",
    "step_warnings",
]

#: a change between two neighbouring grid points larger than this fraction of the
#: quantity's reference (the torque limit; the internal_force / internal_moment limit,
#: or, where none is set, the panel's weight m·g and m·g·ℓ, ℓ the largest grasp offset)
#: is a *step*: it does not shrink when the grid is refined, and no drive follows it
STEP_FRACTION = 0.5


@dataclass(frozen=True)
class Step:
    """A jump of one series between grid points ``i`` and ``i + 1``."""

    quantity: str  # "torque" | "internal_force" | "internal_moment"
    where: str  # e.g. "left.joint2" or "left fx"
    i: int
    s0: float
    s1: float
    jump: float  # |value(i+1) − value(i)|, in the series' unit
    reference: float  # what the jump is measured against
    reference_name: str

    @property
    def relative(self) -> float:
        return self.jump / self.reference


def find_steps(
    s: np.ndarray,
    names: list[str],
    torques: np.ndarray,
    torque_limits: np.ndarray,
    internal: np.ndarray,
    force_ref: tuple[float, str],
    moment_ref: tuple[float, str],
    fraction: float = STEP_FRACTION,
    joint_names: Any = None,
) -> list[Step]:
    """Every step larger than ``fraction`` of its reference, sorted by ``s``.

    ``torques`` (n, N, nj) and ``internal`` (n, N, w) with ``w`` = 3 ``(fx, fy, n)`` or 6;
    ``torque_limits`` is (n, nj). ``joint_names[r]`` names robot ``r``'s
    joints (default ``joint1 …``).
    """
    from ..layout import WRENCH_COMPONENTS

    out: list[Step] = []
    w = internal.shape[2]
    unit = WRENCH_COMPONENTS[w]
    moments = {2} if w == 3 else {3, 4, 5}
    nj = torques.shape[2]
    if joint_names is None:
        joint_names = [[f"joint{j + 1}" for j in range(nj)] for _ in names]

    def scan(series: np.ndarray, ref: float, ref_name: str, quantity: str, where: str) -> None:
        if not (ref > 0 and math.isfinite(ref)):
            return
        d = np.abs(np.diff(series))
        for i in np.flatnonzero(d > fraction * ref):
            out.append(
                Step(
                    quantity,
                    where,
                    int(i),
                    float(s[i]),
                    float(s[i + 1]),
                    float(d[i]),
                    ref,
                    ref_name,
                )
            )

    for r, name in enumerate(names):
        for j in range(nj):
            U = float(torque_limits[r][j])
            scan(
                torques[r, :, j], U, f"its limit {U:g} N·m", "torque", f"{name}.{joint_names[r][j]}"
            )
        for j in range(w):
            ref, ref_name = moment_ref if j in moments else force_ref
            q = "internal_moment" if j in moments else "internal_force"
            scan(internal[r, :, j], ref, ref_name, q, f"{name} {unit[j]}")
    out.sort(key=lambda st: (st.i, st.quantity, st.where))
    return out


def _refs(
    limits: dict[str, float], mass: float, gravity: float, lever: float
) -> tuple[tuple[float, str], tuple[float, str]]:
    w = mass * gravity
    f = limits.get("internal_force", math.inf)
    m = limits.get("internal_moment", math.inf)
    fref = (
        (f, f"the internal_force limit {f:g} N")
        if math.isfinite(f) and f > 0
        else (w, f"the panel weight m·g = {w:.4g} N")
    )
    mref = (
        (m, f"the internal_moment limit {m:g} N·m")
        if math.isfinite(m) and m > 0
        else (w * lever, f"m·g·ℓ = {w * lever:.4g} N·m (ℓ = {lever:g} m, the grasp offset)")
    )
    return fref, mref


def _steps_of(sc: Any, s: np.ndarray, torques: np.ndarray, internal: np.ndarray) -> list[Step]:
    lever = sc.kind.grasp_lever(sc)
    jn = sc.index.joint_names
    fref, mref = _refs(sc.limits.as_dict(), sc.mass, abs(sc.gravity), lever)
    return find_steps(
        s,
        [r.name for r in sc.robots],
        torques,
        np.array([r.torque_limits for r in sc.robots], dtype=float),
        internal,
        fref,
        mref,
        joint_names=jn,
    )


def plan_steps(res: Any) -> list[Step]:
    """The steps of a :class:`~colift.planning.result.PlanResult` (none for an infeasible one)."""
    if not res.ok:
        return []
    return _steps_of(res.scenario, res.s, res.torques, res.internal)


def _places(steps: list[Step], switches: list[tuple[float, str]]) -> str:
    idx = sorted({st.i for st in steps})
    parts = []
    for i in idx[:4]:
        st = next(x for x in steps if x.i == i)
        at = [k for s_sw, k in switches if st.s0 - 1e-12 <= s_sw <= st.s1 + 1e-12]
        note = f" ({at[0].replace('_to_', '→')} switch)" if at else ""
        parts.append(f"s={st.s0:.4g}–{st.s1:.4g}{note}")
    more = f" and {len(idx) - 4} more" if len(idx) > 4 else ""
    return ", ".join(parts) + more


def step_warnings(res: Any) -> tuple[str, ...]:
    """Plain-language warnings about steps between neighbouring grid points.

    One message per quantity (joint torques, internal force, internal moment), naming
    the largest step and where steps occur; threshold :data:`STEP_FRACTION`.
    """
    steps = plan_steps(res)
    switches = [(p.s, p.kind) for p in res.switching]
    out = []
    labels = {
        "internal_force": ("internal force", "N"),
        "internal_moment": ("internal moment", "N·m"),
        "torque": ("joint torque", "N·m"),
    }
    for q in ("internal_force", "internal_moment", "torque"):
        sel = [st for st in steps if st.quantity == q]
        if not sel:
            continue
        big = max(sel, key=lambda st: st.relative)
        what, unit = labels[q]
        out.append(
            f"{what} steps between neighbouring grid points at {_places(sel, switches)}: "
            f"largest {big.where} by {big.jump:.4g} {unit} ({100 * big.relative:.0f} % of "
            f"{big.reference_name}; threshold {100 * STEP_FRACTION:.0f} %): a real drive cannot "
            "follow such a step"
        )
    return tuple(out)


#: an interior ṡ below this fraction of the speeds on both sides of it is reported as
#: "nearly stops"
CRAWL = 1e-3


#: a profile that never exceeds this ṡ [1/s] crawls along the whole path (T > 10⁴ s)
CRAWL_PEAK = 1e-4


def _crawl_warning(s: np.ndarray, x: np.ndarray) -> tuple[str, ...]:
    """A warning for a feasible profile that (almost) comes to rest inside the path.

    A near-stop is a deep valley: an interior ``ṡ`` below ``CRAWL`` times the peak
    ``ṡ`` reached before it *and* the peak reached after it. The approach to a
    boundary at rest is no valley (``ṡ`` only rises away from it), so the first grid
    point after the start, slow on a fine grid (``ṡ ≈ √(2 s̈ Δs)``), is not reported.
    A profile whose peak ``ṡ`` is below ``CRAWL_PEAK`` (more than hours for the path)
    has no valley to speak of and is reported as a whole.
    """
    sd = np.sqrt(np.maximum(x, 0.0))
    if sd.size < 3 or sd.max() <= 0:
        return ()
    if sd.max() < CRAWL_PEAK:
        return (
            f"the profile nearly stops everywhere (ṡ ≤ {sd.max():.3g} 1/s along the whole "
            "path), which makes the motion very slow",
        )
    before = np.maximum.accumulate(sd)[:-2]  # peak over sd[:i], i = 1 … N−2
    after = np.maximum.accumulate(sd[::-1])[::-1][2:]  # peak over sd[i+1:]
    inner = sd[1:-1]
    valley = inner < CRAWL * np.minimum(before, after)
    if not np.any(valley):
        return ()
    i = 1 + int(np.argmin(np.where(valley, inner, np.inf)))
    return (
        f"the profile nearly stops at s={s[i]:.4g} (ṡ = {sd[i]:.3g} 1/s, peak "
        f"{sd.max():.3g} 1/s), which makes the motion very slow",
    )


def limit_checks(
    pb: Any, F: np.ndarray, F_int: np.ndarray, enforced: bool
) -> dict[str, dict[str, Any]]:
    """Each ``[limits]`` quantity's limit, peak along the plan's nodes, whether it was
    enforced and is satisfied (JSON ``limits``)."""
    lim = pb.scenario.limits
    out: dict[str, dict[str, Any]] = {}
    fc, mc = pb.index.force_components, pb.index.moment_components
    spec = [
        ("internal_force", F_int, fc),
        ("internal_moment", F_int, mc),
        ("grasp_force", F, fc),
        ("grasp_moment", F, mc),
    ]
    ix = pb.index
    for name, arr, comps in spec:
        v = getattr(lim, name)
        a = arr.reshape(arr.shape[0], ix.n, ix.w)[:, :, list(comps)]
        peak = float(np.max(np.abs(a))) if a.size else 0.0
        ok = bool(peak <= v * (1 + 1e-6) + 1e-9)
        out[name] = {
            "limit": v if np.isfinite(v) else None,
            "peak": peak,
            "enforced": enforced and bool(np.isfinite(v)),
            "satisfied": ok,
        }
    return out
