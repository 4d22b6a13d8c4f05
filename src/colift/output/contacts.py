"""MuJoCo's own distances along a replay (issue 21): the clearance check's pairs
measured on the replay's detection-only geoms.

The kind builds the replay's scene with its collision world's bodies as geoms that
take no part in the physics (:attr:`~colift.robots.base.Replay.contact_geoms`: the
same shapes as the clearance check's, ``contype = conaffinity = 0``, massless); the
replay records their poses at its recorded steps, and here ``mujoco.mj_geomDistance``
measures every pair the clearance check would (:func:`~colift.planning.clearance.pairs_of`:
the same classes, defaults and ``allowed_contacts`` left out) at every recorded step,
on a scratch ``MjData`` so the replay's own state is never touched. A pair is in
contact where its distance is below 0 (MuJoCo's penetration depth). The geoms'
bounding spheres bound every distance from below at once; MuJoCo computes only where
a bound is below 0 (the pair may touch) or, in increasing bound, below its class's
nearest distance found (it may be the class's smallest): the report is what every
distance would give.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from ..planning.clearance import CLASSES, Pairs

__all__ = ["DISTMAX", "Contacts", "measure_contacts"]

#: the farthest distance MuJoCo is asked to measure [m]: a pair farther apart is
#: reported at this distance (``mj_geomDistance``'s ``distmax``)
DISTMAX = 1000.0


@dataclass(frozen=True)
class Contacts:
    """What MuJoCo measured along a replay (the simulate output's ``contacts``).

    ``min`` [m] is the smallest distance of any checked pair at any recorded step,
    ``pair`` the two bodies, ``t`` [s] (the replay's clock) and ``s`` (the path's
    ``s(t)`` there) where; ``per_class`` the same for each class that has pairs
    (``{"min", "pair", "t", "s", "steps_in_contact"}``). ``steps`` and ``pairs``
    count what was measured; ``touching`` names the pairs below 0 at some step and
    ``steps_in_contact`` counts the steps where any pair is; ``judged``: whether the
    verdict holds contacts against its limit of 0 (the plan's scenario checks its
    clearance, ``[planner] collision_check``), else they are reported only; ``exact``
    the distances MuJoCo computed (the rest were bounded away, :func:`lower_bounds`).
    """

    min: float
    pair: tuple[str, str]
    t: float
    s: float
    per_class: dict[str, dict[str, Any]]
    steps: int
    pairs: int
    touching: tuple[tuple[str, str], ...]
    steps_in_contact: int
    judged: bool
    exact: int = 0

    def as_dict(self) -> dict[str, Any]:
        return {
            "min": self.min,
            "pair": list(self.pair),
            "t": self.t,
            "s": self.s,
            "per_class": self.per_class,
            "steps": self.steps,
            "pairs": self.pairs,
            "touching": [list(p) for p in self.touching],
            "steps_in_contact": self.steps_in_contact,
            "judged": self.judged,
            "exact": self.exact,
        }

    def row(self) -> dict[str, Any]:
        """The verdict's ``contacts`` row: the pairs in contact (limit 0 where judged)."""
        n = len(self.touching)
        return {
            "value": n,
            "limit": 0 if self.judged else None,
            "ok": n == 0 or not self.judged,
            "steps": self.steps_in_contact,
            "pairs": [list(p) for p in self.touching],
        }

    def line(self) -> str:
        """One line for the verdict table."""
        a, b = self.pair
        return (
            f"MuJoCo's smallest distance {self.min:.4f} m ({a} – {b}) at t={self.t:.4f} s, "
            f"s={self.s:.4f}; {len(self.touching)} pairs in contact at {self.steps_in_contact} "
            f"of {self.steps} steps ({self.pairs} pairs)"
        )


#: distances held at once [entries]: the recorded steps are measured in chunks of
#: this many pairs × steps (a 100 s replay of 500 pairs would hold 2.5e7)
CHUNK = 1_000_000


def measure_contacts(
    model: Any,
    geoms: np.ndarray,
    pairs: Pairs,
    xpos: np.ndarray,
    xmat: np.ndarray,
    t: np.ndarray,
    s: np.ndarray,
    judged: bool,
) -> Contacts | None:
    """Every pair's distance at every recorded step: the geoms ``geoms`` (B,) of the
    bodies ``pairs`` indexes, at poses ``xpos`` (R, B, 3) and ``xmat`` (R, B, 9)
    (``data.geom_xpos``/``geom_xmat`` at the recorded steps, times ``t`` (R,), the
    path's ``s`` (R,)), a chunk of steps at a time (:data:`CHUNK`). ``None`` where
    there is no pair."""
    if not pairs.a.size or not t.size:
        return None
    tally = _Tally(pairs)
    step = max(1, CHUNK // pairs.a.size)
    for lo in range(0, t.size, step):
        tally.add(
            _needed_distances(model, geoms, pairs, xpos[lo : lo + step], xmat[lo : lo + step]), lo
        )
    per_class = {}
    for c, name in enumerate(CLASSES):
        if np.any(pairs.cls == c):
            r, p = (int(v) for v in tally.where[c])
            per_class[name] = {
                "min": float(tally.best[c]),
                "pair": list(pairs.name(p)),
                "t": float(t[r]),
                "s": float(s[r]),
                "steps_in_contact": int(tally.in_contact[c]),
            }
    top = min(per_class.values(), key=lambda e: e["min"])
    return Contacts(
        min=top["min"],
        pair=(top["pair"][0], top["pair"][1]),
        t=top["t"],
        s=top["s"],
        per_class=per_class,
        steps=int(t.size),
        pairs=int(pairs.a.size),
        touching=tuple(pairs.name(int(p)) for p in np.flatnonzero(tally.hit)),
        steps_in_contact=tally.steps,
        judged=judged,
        exact=tally.exact,
    )


class _Tally:
    """What the report keeps of the chunks' distances: each class's smallest and its
    step and pair, its steps in contact; the pairs ever in contact, the steps with any,
    the distances computed."""

    def __init__(self, pairs: Pairs) -> None:
        C = len(CLASSES)
        self.cls = pairs.cls
        self.best, self.where = np.full(C, np.inf), np.zeros((C, 2), dtype=int)
        self.in_contact = np.zeros(C, dtype=int)
        self.hit = np.zeros(pairs.a.size, dtype=bool)
        self.steps = self.exact = 0

    def add(self, D: np.ndarray, lo: int) -> None:
        """The distances ``D`` (steps, P) of the steps from ``lo`` (NaN: bounded away)."""
        touch = D < 0  # (NaN is not)
        for c in range(len(CLASSES)):
            cols = np.flatnonzero(self.cls == c)
            if cols.size:
                r, k = np.unravel_index(int(np.nanargmin(D[:, cols])), (D.shape[0], cols.size))
                if D[r, cols[k]] < self.best[c]:
                    self.best[c], self.where[c] = D[r, cols[k]], (lo + r, cols[k])
                self.in_contact[c] += int(np.any(touch[:, cols], axis=1).sum())
        self.hit |= np.any(touch, axis=0)
        self.steps += int(np.any(touch, axis=1).sum())
        self.exact += int(np.isfinite(D).sum())


def distances(
    model: Any, geoms: np.ndarray, pairs: Pairs, xpos: np.ndarray, xmat: np.ndarray
) -> np.ndarray:
    """MuJoCo's distance (``mj_geomDistance``, up to :data:`DISTMAX`) of every pair
    at every pose, (R, P) [m]."""
    R, P = xpos.shape[0], pairs.a.size
    poses = _Poses(model, mujoco.MjData(model), geoms, pairs, xpos, xmat)
    return poses.at(np.repeat(np.arange(R), P), np.tile(np.arange(P), R)).reshape(R, P)


@dataclass(frozen=True)
class _Poses:
    """The geoms ``geoms`` of the bodies ``pairs`` indexes at the recorded poses
    ``xpos`` (R, B, 3), ``xmat`` (R, B, 9), placed on a scratch ``data`` to measure."""

    model: Any
    data: Any
    geoms: np.ndarray
    pairs: Pairs
    xpos: np.ndarray
    xmat: np.ndarray

    def at(self, r: np.ndarray, p: np.ndarray) -> np.ndarray:
        """MuJoCo's distances of the pairs ``p`` at the poses ``r`` (aligned (K,)),
        pose by pose (``mj_geomDistance`` reads the geoms' world poses alone)."""
        out = np.empty(r.size)
        ga = self.geoms[self.pairs.a[p]].tolist()
        gb = self.geoms[self.pairs.b[p]].tolist()
        data, last = self.data, -1
        for k in np.argsort(r, kind="stable").tolist():
            if r[k] != last:
                last = int(r[k])
                data.geom_xpos[self.geoms] = self.xpos[last]
                data.geom_xmat[self.geoms] = self.xmat[last]
            out[k] = mujoco.mj_geomDistance(self.model, data, ga[k], gb[k], DISTMAX, None)
        return out


#: the first batch of distances computed per class (it doubles while needed)
FIRST_BATCH = 64


def _needed_distances(
    model: Any, geoms: np.ndarray, pairs: Pairs, xpos: np.ndarray, xmat: np.ndarray
) -> np.ndarray:
    """The distances (R, P) that decide the report, ``NaN`` elsewhere: every pair and
    step whose bound (:func:`lower_bounds`) is below 0 (it may touch), and in each
    class, in increasing bound, every one whose bound is below the class's nearest
    distance computed so far (none left out can be nearer)."""
    lb = lower_bounds(model, geoms, pairs, xpos, xmat)
    poses = _Poses(model, mujoco.MjData(model), geoms, pairs, xpos, xmat)
    D = np.full(lb.shape, np.nan)
    r, p = np.nonzero(lb < 0)
    D[r, p] = poses.at(r, p)
    for c in range(len(CLASSES)):
        cols = np.flatnonzero(pairs.cls == c)
        if not cols.size:
            continue
        flat = lb[:, cols].ravel()
        order = np.argsort(flat, kind="stable")
        best = np.nanmin(D[:, cols]) if np.isfinite(D[:, cols]).any() else np.inf
        pos, batch = 0, FIRST_BATCH
        while pos < order.size and flat[order[pos]] < best:
            take = order[pos : pos + batch]
            take = take[flat[take] < best]
            rr, pp = take // cols.size, cols[take % cols.size]
            todo = np.isnan(D[rr, pp])
            D[rr[todo], pp[todo]] = poses.at(rr[todo], pp[todo])
            best = min(best, float(np.nanmin(D[rr, pp])))
            pos, batch = pos + batch, 2 * batch
    return D


def lower_bounds(
    model: Any, geoms: np.ndarray, pairs: Pairs, xpos: np.ndarray, xmat: np.ndarray
) -> np.ndarray:
    """A lower bound of every pair's distance at every pose, (R, P) [m]: the gap
    between the geoms' bounding spheres (MuJoCo's ``geom_rbound`` about each geom's
    origin); with a plane (its ``rbound`` is 0), the other's centre's height above it
    less its radius."""
    rb = model.geom_rbound[geoms]
    plane = model.geom_type[geoms] == mujoco.mjtGeom.mjGEOM_PLANE
    a, b = pairs.a, pairs.b
    out = np.linalg.norm(xpos[:, b] - xpos[:, a], axis=-1) - rb[a] - rb[b]
    for mine, other in ((a, b), (b, a)):
        f = np.flatnonzero(plane[mine])
        if f.size:
            normal = xmat[:, mine[f]][..., [2, 5, 8]]  # the plane's z axis, (R, f, 3)
            up = xpos[:, other[f]] - xpos[:, mine[f]]
            out[:, f] = np.einsum("rfk,rfk->rf", normal, up) - rb[other[f]]
    return out
