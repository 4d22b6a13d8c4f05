"""What binds where along a plan, from its result document (:func:`row_use`).

Every limit row of the plan (each joint's torque, velocity and acceleration where a
limit is set, each robot's internal and grasp force and moment where ``[limits]`` sets
one) as ``|value| / limit`` at the grid points; a row *binds* at a point where it is
within :data:`BIND_TOL` of its limit. The figures draw the rows that bind as a map
under the phase plane and label the common MVC and the edges of the s̈ band by them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["BIND_TOL", "COVER", "RowUse", "edge_labels", "row_use", "segments", "time_share"]

#: a row within 0.1 % of its limit binds there
BIND_TOL = 1e-3


@dataclass(frozen=True)
class RowUse:
    """``ratio`` (N, R): ``|value| / limit`` of row ``r`` at grid point ``i``;
    ``labels`` (R,) such as ``right.wrist_1_joint velocity``; ``s``, ``t`` (N,)."""

    s: np.ndarray
    t: np.ndarray
    ratio: np.ndarray
    labels: tuple[str, ...]

    @property
    def binds(self) -> np.ndarray:
        """(N, R) booleans: the row is within :data:`BIND_TOL` of its limit."""
        return self.ratio >= 1.0 - BIND_TOL


def _rate_rows(doc: dict[str, Any], names: list[str], jn: dict[str, list[str]]) -> list[Any]:
    """``(label, |value| / limit)`` of each torque, velocity and acceleration row."""
    out = []
    for key, lim_key, kind in (
        ("torques", "torque_limits", "torque"),
        ("qd", "velocity_limits", "velocity"),
        ("qdd", "acceleration_limits", "acceleration"),
    ):
        for name in names:
            lim = doc.get(lim_key, {}).get(name)
            if lim is None or key not in doc:
                continue
            vals = np.abs(np.asarray(doc[key][name], dtype=float))
            for j, v in enumerate(lim):
                if v is not None and np.isfinite(v) and v > 0:
                    out.append((f"{name}.{jn[name][j]} {kind}", vals[:, j] / float(v)))
    return out


def _wrench_rows(doc: dict[str, Any], names: list[str], comps: tuple[str, ...]) -> list[Any]:
    """``(label, max |component| / limit)`` of each robot's limited wrench rows."""
    out = []
    for field, key in (
        ("internal_force", "internal_wrenches"),
        ("internal_moment", "internal_wrenches"),
        ("grasp_force", "wrenches"),
        ("grasp_moment", "wrenches"),
    ):
        v = doc.get("limits", {}).get(field, {}).get("limit")
        if v is None or key not in doc:
            continue
        cols = [j for j, c in enumerate(comps) if c.startswith("n") == field.endswith("moment")]
        for name in names:
            w = np.abs(np.asarray(doc[key][name], dtype=float))[:, cols]
            out.append((f"{name} {field.replace('_', ' ')}", w.max(axis=1) / max(float(v), 1e-12)))
    return out


def row_use(doc: dict[str, Any]) -> RowUse:
    """Every limit row's use at the grid points of a feasible plan's document."""
    from ..layout import WRENCH_COMPONENTS

    names = list(doc["torques"])
    ix = None
    try:
        from .document import scenario_of

        ix = scenario_of(doc).index
    except Exception:  # noqa: BLE001 - a document without a readable scenario
        pass
    jn = {
        n: (
            [lab.split(".", 1)[1] for lab in ix.labels[ix.joints(i)]]
            if ix is not None
            else [f"joint{j + 1}" for j in range(np.asarray(doc["torques"][n]).shape[1])]
        )
        for i, n in enumerate(names)
    }
    w = np.asarray(doc["wrenches"][names[0]]).shape[1] if "wrenches" in doc else 3
    rows = _rate_rows(doc, names, jn) + _wrench_rows(doc, names, WRENCH_COMPONENTS[w])
    s = np.asarray(doc["s"], dtype=float)
    ratio = np.stack([r for _, r in rows], axis=1) if rows else np.zeros((s.size, 0))
    return RowUse(s, np.asarray(doc["t"], dtype=float), ratio, tuple(lab for lab, _ in rows))


def time_share(mask: np.ndarray, t: np.ndarray) -> float:
    """The share of the motion's time during which ``mask`` (N,) holds: each grid
    point stands for half of each interval beside it."""
    dt = np.diff(t)
    if dt.size == 0 or t[-1] <= t[0]:
        return 0.0
    weight = np.zeros_like(t)
    weight[:-1] += 0.5 * dt
    weight[1:] += 0.5 * dt
    return float(np.sum(weight * mask) / (t[-1] - t[0]))


def segments(mask: np.ndarray, s: np.ndarray) -> list[tuple[float, float]]:
    """Runs of ``mask`` (N,) as ``(s_start, s_end)``: each grid point spans half-way
    to its neighbours (the first and last from the path's ends)."""
    edges = np.concatenate([[s[0]], 0.5 * (s[1:] + s[:-1]), [s[-1]]])
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    d = np.diff(m.astype(int))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return [(float(edges[a]), float(edges[b])) for a, b in zip(starts, ends, strict=True)]


#: a row at its limit at this share of a run's points names the whole run
COVER = 0.8


def edge_labels(use: RowUse, on_edge: np.ndarray) -> list[tuple[float, float, str]]:
    """``(s_start, s_end, row)`` of each run of grid points where a curve is met
    (``on_edge``, N) by rows at their limit. A run in which one row is at its limit at
    :data:`COVER` of the points is named by it, with ``+k`` for the k other rows at
    their limit somewhere in it (rows that take turns within :data:`BIND_TOL` do not
    cut it into pieces); otherwise each point is named by its most used row."""
    binds = use.binds & on_edge[:, None]
    out = []
    for a, b in segments(binds.any(axis=1), use.s):
        inside = (use.s >= a) & (use.s <= b) & binds.any(axis=1)
        cover = binds[inside].mean(axis=0)
        best = int(np.argmax(cover))
        if cover[best] >= COVER:
            k = int(np.count_nonzero(cover > 0)) - 1
            out.append((a, b, use.labels[best] + (f" +{k}" if k else "")))
            continue
        top = np.where(binds, use.ratio, -np.inf)
        who = np.where(inside, np.argmax(top, axis=1), -1)
        for r in np.unique(who[who >= 0]):
            out += [(c, d, use.labels[r]) for c, d in segments(who == r, use.s)]
    return sorted(out)
