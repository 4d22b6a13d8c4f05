"""The clearance check (issue 21): the smallest distance between the arms, the panel,
the obstacles and the floor along the whole plan.

The robots' kind knows its bodies and their distances (``RobotKind.collision_world``:
links, panel, obstacles, floor); this module chooses the pairs, sorts them into
classes and finds the smallest distance of each class at every checked point:

- ``arm-arm``: every link of one robot with every link of another;
- ``arm-self``: two links of one robot, adjacent links excluded;
- ``arm-panel``: a link with the panel, the links that hold it excluded;
- ``arm-obstacle``: a link with an obstacle or the floor (a robot's base links with
  the floor excluded: it stands there);
- ``panel-obstacle``: the panel with an obstacle or the floor.

Pairs named in ``[planner] allowed_contacts`` are left out too. The points are the
plan's grid points and the continuous-time check's samples inside every interval.

The exact smallest distance of each class with few exact distances (the broad phase):
the kind bounds a pair's distance from below at any point, and bounds how far each body
moves from one point to the next (a two-link pair of one arm: how far one moves in the
other's axes), so between two points a pair's distance is at least the mean of its
bounds there less half of how far it may change in between. Coarse to fine along ``s``,
only the intervals and pairs where that could be below the class's nearest distance
found are opened; the points inside them bounded, then computed exactly in increasing
bound until the next bound is within :data:`TIE` (0.1 mm) of the nearest found: none
left out can be nearer than that less 0.1 mm (nor below the required clearance where
the nearest found is not).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..core.shapes import Body
from ..problem.points import Points, build_points
from ..problem.problem import Problem
from ..scenario import Scenario
from .continuous import interval_points
from .result import PlanResult

__all__ = [
    "CLASSES",
    "TIE",
    "Clearance",
    "Pairs",
    "check_clearance",
    "pairs_of",
    "profile_minima",
    "times_at",
    "with_clearance",
]

#: the pair classes, in the order the result lists them
CLASSES = ("arm-arm", "arm-self", "arm-panel", "arm-obstacle", "panel-obstacle")
#: points placed and bounded at once (the bounds are (points, pairs) arrays)
CHUNK = 4096


@dataclass(frozen=True)
class Pairs:
    """The checked pairs: body indices ``a``, ``b`` (P,), class index ``cls`` (P,)."""

    bodies: tuple[Body, ...]
    a: np.ndarray
    b: np.ndarray
    cls: np.ndarray

    def name(self, p: int) -> tuple[str, str]:
        return self.bodies[int(self.a[p])].name, self.bodies[int(self.b[p])].name


def _class_of(x: Body, y: Body) -> str | None:
    """The class of the pair, ``None`` where it is not checked by default."""
    kinds = {x.kind, y.kind}
    if kinds == {"arm"}:
        if x.robot != y.robot:
            return "arm-arm"
        return None if x.adjacent(y) else "arm-self"
    if kinds == {"arm", "panel"}:
        return None if (x if x.kind == "arm" else y).holds else "arm-panel"
    if kinds == {"arm", "obstacle"}:
        arm, ob = (x, y) if x.kind == "arm" else (y, x)
        return None if (ob.name == "floor" and arm.root) else "arm-obstacle"
    if kinds == {"panel", "obstacle"}:
        return "panel-obstacle"
    return None  # two obstacles never move


def _matches(name: str, body: Body) -> bool:
    return name == body.name or (bool(body.link) and name == body.link)


def pairs_of(sc: Scenario, bodies: tuple[Body, ...]) -> Pairs:
    """Every pair of ``bodies`` checked in ``sc`` (defaults and ``allowed_contacts``
    left out), each with its class."""
    allowed = sc.planner.allowed_contacts
    a, b, cls = [], [], []
    for i, x in enumerate(bodies):
        for j in range(i + 1, len(bodies)):
            y = bodies[j]
            c = _class_of(x, y)
            if c is None:
                continue
            if any(
                (_matches(p, x) and _matches(q, y)) or (_matches(p, y) and _matches(q, x))
                for p, q in allowed
            ):
                continue
            a.append(i)
            b.append(j)
            cls.append(CLASSES.index(c))
    ints = lambda v: np.asarray(v, dtype=int)  # noqa: E731
    return Pairs(bodies, ints(a), ints(b), ints(cls))


def profile_minima(placed: Any, pairs: Pairs) -> tuple[np.ndarray, np.ndarray]:
    """The smallest distance of each class at every point, (M, C) (``inf``: no pair of
    that class), and its pair (M, C) (``-1``): at each point the pair of least bound
    exactly, then every pair whose bound lies below that distance (for figures)."""
    lb = placed.grid(pairs.a, pairs.b)  # (M, P)
    M = lb.shape[0]
    best = np.full((M, len(CLASSES)), np.inf)
    which = np.full((M, len(CLASSES)), -1)
    rows = np.arange(M)
    for c in range(len(CLASSES)):
        cols = np.flatnonzero(pairs.cls == c)
        if not cols.size:
            continue
        lbc = lb[:, cols]
        first = np.argmin(lbc, axis=1)
        d = np.full(lbc.shape, np.nan)
        d[rows, first] = placed.distance(rows, pairs.a[cols[first]], pairs.b[cols[first]])
        m, j = np.nonzero((lbc < d[rows, first][:, None]) & np.isnan(d))
        d[m, j] = placed.distance(m, pairs.a[cols[j]], pairs.b[cols[j]])
        k = np.nanargmin(d, axis=1)
        best[:, c] = d[rows, k]
        which[:, c] = cols[k]
    return best, which


#: the first batch of exact distances per class and level (it doubles while needed)
FIRST_BATCH = 32
#: the strides through the points (in increasing ``s``) of the coarse-to-fine search
STRIDES = (64, 16, 4, 1)
#: a pair whose bound is within this of the nearest distance found is not computed [m]:
#: the smallest distance of a class is exact to this (else the ties of an exact bound,
#: e.g. a link turning above the floor, and the points around a flat minimum would all
#: be computed)
TIE = 1e-4


def _cutoff(nearest: Any, required: float) -> Any:
    """Below which a bound is computed, given a class's nearest distance so far: within
    :data:`TIE` of it, and any bound that could be below both it and the required
    clearance (so the verdict is exact, whatever ``TIE``)."""
    return np.maximum(nearest - TIE, np.minimum(nearest, required))


def _tighten(
    placed: Any,
    pairs: Pairs,
    L: np.ndarray,
    idx: np.ndarray,
    prev: np.ndarray | None,
    best: list,
    required: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The bounds ``L`` (M, P) at the points ``idx`` of a level: from the level before
    (``prev``), a distance falls by at most how far the two bodies move in between
    (``PlacedBodies.sweep``); where that leaves a pair below its class's nearest
    distance so far, the kind's own bound too (at the first level: everywhere). Returns
    the points and pairs whose own bound was computed."""
    if prev is not None:
        for right in (False, True):
            k = np.searchsorted(prev, idx, side="left" if right else "right") - (not right)
            k = np.clip(k, 0, prev.size - 1)
            move = placed.sweep(prev[k], idx)  # (K, B)
            L[idx] = np.maximum(L[idx], L[prev[k]] - move[:, pairs.a] - move[:, pairs.b])
    limit = _cutoff(np.array([b[0] for b in best]), required)[pairs.cls]  # (P,)
    r, j = np.nonzero(L[idx] < limit)
    m = idx[r]
    L[m, j] = np.maximum(L[m, j], placed.bounds(m, pairs.a[j], pairs.b[j]))
    return m, j


def _class_minima(
    placed: Any, pairs: Pairs, s: np.ndarray, best: list[tuple], required: float
) -> int:
    """Update ``best[c] = (distance, pair, point's s)`` of each class with the points
    of ``placed`` (at ``s``, increasing); returns the exact distances computed.

    Each pair's distance changes between two points by at most its reach ``S``
    (:func:`_reach`), so between two points ``k0 < k1`` where it is at least ``L0`` and
    ``L1`` it is at least ``(L0 + L1 − (S(k1) − S(k0))) / 2`` everywhere. Coarse to fine
    (:data:`STRIDES`): at the first level every pair is bounded (the kind's bound) at
    every point of the level, and computed in increasing bound while that bound is
    below its class's cutoff (:func:`_settle`); at each next level, only the pairs and
    intervals whose bound is below the cutoff are opened, their points inside bounded
    from the interval's ends and settled alike. An interval closed, or a point settled,
    at some level stays so (cutoffs only fall), so at the last level no pair and point
    left out can be nearer than the nearest found less :data:`TIE`, nor below
    ``required`` where the nearest found is not (:func:`_cutoff`)."""
    M, P = s.shape[0], pairs.a.size
    if placed.exact:  # the bounds are the distances
        return _exact_minima(placed, pairs, s, best, required)
    L = np.full((M, P), -np.inf)  # lower bounds, tightened in place
    reach = _Reach(placed, pairs, M)
    level = np.union1d(np.arange(0, M, STRIDES[0]), [M - 1])
    cols = np.arange(P)
    m, j = np.repeat(level, P), np.tile(cols, level.size)
    calls = _settle(placed, pairs, L, m, j, s, best, required)
    lo, hi, j = np.repeat(level[:-1], P), np.repeat(level[1:], P), np.tile(cols, level.size - 1)
    for before, stride in zip(STRIDES[:-1], STRIDES[1:], strict=True):
        lo, hi, j = _open(L, reach, lo, hi, j, pairs, best, required)
        if before == STRIDES[0]:  # the pairs still open: their own, tighter, reach
            reach.refine(placed, np.unique(j))
            lo, hi, j = _open(L, reach, lo, hi, j, pairs, best, required)
        q = lo[:, None] + stride * np.arange(before // stride)[None, :]  # sub-intervals' starts
        inside = q < hi[:, None]
        sub_lo, row = q[inside], np.nonzero(inside)[0]
        sub_hi = np.minimum(sub_lo + stride, hi[row])
        new = sub_lo > lo[row]  # the points of this level inside an open interval
        m, r = sub_lo[new], row[new]
        jm = j[r]
        L[m, jm] = np.maximum(
            L[lo[r], jm] - reach.span(lo[r], m, jm), L[hi[r], jm] - reach.span(m, hi[r], jm)
        )
        calls += _settle(placed, pairs, L, m, jm, s, best, required)
        lo, hi, j = sub_lo, sub_hi, j[row]
    return calls


def _open(
    L: np.ndarray,
    reach: _Reach,
    lo: np.ndarray,
    hi: np.ndarray,
    j: np.ndarray,
    pairs: Pairs,
    best: list[tuple],
    required: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The intervals ``(lo, hi)`` of the pairs ``j`` with points inside where the
    distance may be below the class's cutoff: ``(L(lo) + L(hi) − span) / 2`` is the
    least it can be between (it falls from either end by at most the reach)."""
    cut = _cutoff(np.array([b[0] for b in best]), required)[pairs.cls[j]]
    low = 0.5 * (L[lo, j] + L[hi, j] - reach.span(lo, hi, j))
    keep = (hi - lo > 1) & (low < cut)
    return lo[keep], hi[keep], j[keep]


class _Reach:
    """How far each pair's distance may change between two points, at most: the sum
    of the two bodies' sweeps over every step between them (the bound of one move is
    at most the sum of its steps'), or where :meth:`refine` d, the sum over the steps of
    the kind's pair steps where they are tighter."""

    def __init__(self, placed: Any, pairs: Pairs, M: int) -> None:
        k = np.arange(M - 1)
        self.pairs, self.move = pairs, placed.sweep(k, k + 1)  # (M − 1, B)
        self.body = np.zeros((M, self.move.shape[1]))
        np.cumsum(self.move, axis=0, out=self.body[1:])
        self.col = np.full(pairs.a.size, -1)  # the pair's column of ``own``, -1: none
        self.own = np.zeros((M, 0))

    def span(self, k0: np.ndarray, k1: np.ndarray, j: np.ndarray) -> np.ndarray:
        """The reach of pairs ``j`` from points ``k0`` to ``k1 ≥ k0`` (aligned), (K,)."""
        a, b, S = self.pairs.a[j], self.pairs.b[j], self.body
        out = (S[k1, a] - S[k0, a]) + (S[k1, b] - S[k0, b])
        c = self.col[j]
        t = np.flatnonzero(c >= 0)
        if t.size:
            own = self.own[k1[t], c[t]] - self.own[k0[t], c[t]]
            out[t] = np.minimum(out[t], own)
        return out

    def refine(self, placed: Any, cols: np.ndarray) -> None:
        """The pairs ``cols``' steps bounded by the kind's pair steps too."""
        cols = cols[self.col[cols] < 0]
        M = self.body.shape[0]
        if M < 2 or not cols.size:
            return
        own = placed.pair_steps(self.pairs.a[cols], self.pairs.b[cols])  # (M − 1, n)
        some = np.isfinite(own).any(axis=0)  # the kind's own bound for the pair
        cols, own = cols[some], own[:, some]
        step = np.minimum(self.move[:, self.pairs.a[cols]] + self.move[:, self.pairs.b[cols]], own)
        S = np.zeros((M, cols.size))
        np.cumsum(step, axis=0, out=S[1:])
        self.col[cols] = self.own.shape[1] + np.arange(cols.size)
        self.own = np.hstack([self.own, S])


def _settle(
    placed: Any,
    pairs: Pairs,
    L: np.ndarray,
    m: np.ndarray,
    j: np.ndarray,
    s: np.ndarray,
    best: list[tuple],
    required: float,
) -> int:
    """The pairs ``j`` at the points ``m`` (aligned) whose bound ``L`` is below their
    class's cutoff: the kind's own bound, then exact distances in increasing bound, in
    growing batches, while the next bound is below the class's cutoff (computed ones
    keep their distance as their bound). Returns the distances computed."""
    near = L[m, j] < _cutoff(np.array([b[0] for b in best]), required)[pairs.cls[j]]
    m, j = m[near], j[near]
    L[m, j] = np.maximum(L[m, j], placed.bounds(m, pairs.a[j], pairs.b[j]))
    calls = 0
    for c in range(len(CLASSES)):
        k = np.flatnonzero(pairs.cls[j] == c)
        if not k.size:
            continue
        mc, jc = m[k], j[k]
        flat = L[mc, jc]
        open_ = np.flatnonzero(flat < _cutoff(best[c][0], required))
        order = open_[np.argsort(flat[open_], kind="stable")]
        pos, batch = 0, FIRST_BATCH
        while pos < order.size and flat[order[pos]] < _cutoff(best[c][0], required):
            take = order[pos : pos + batch]
            take = take[flat[take] < _cutoff(best[c][0], required)]
            mm, jj = mc[take], jc[take]
            d = placed.distance(mm, pairs.a[jj], pairs.b[jj])
            L[mm, jj] = np.maximum(L[mm, jj], d)  # (a bound below d never helps)
            calls += d.size
            i = int(np.argmin(d))
            if d[i] < best[c][0]:
                best[c] = (float(d[i]), int(jj[i]), float(s[mm[i]]))
            pos, batch = pos + batch, 2 * batch
    return calls


#: the strides of the search where the kind's bounds are its distances: the grid
#: points (every third point with two samples per interval), then every point
EXACT_STRIDES = (3, 1)


def _exact_minima(
    placed: Any, pairs: Pairs, s: np.ndarray, best: list[tuple], required: float
) -> int:
    """:func:`_class_minima` where the kind's bounds are its distances: each level's
    points whose bound (after :func:`_tighten`) is below their class's nearest are
    computed, and those are the distances."""
    M = s.shape[0]
    L = np.full((M, pairs.a.size), -np.inf)
    calls, prev = 0, None
    for stride in EXACT_STRIDES:
        idx = np.union1d(np.arange(0, M, stride), [M - 1])
        m, j = _tighten(placed, pairs, L, idx, prev, best, required)
        calls += m.size
        for c in range(len(CLASSES)):
            k = np.flatnonzero(pairs.cls[j] == c)
            if k.size:
                i = k[int(np.argmin(L[m[k], j[k]]))]
                if L[m[i], j[i]] < best[c][0]:
                    best[c] = (float(L[m[i], j[i]]), int(j[i]), float(s[m[i]]))
        prev = idx
    return calls


def times_at(s_q: np.ndarray, s: np.ndarray, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The plan's time at path points ``s_q`` (grid ``s``, ``ṡ²`` at its nodes ``x``,
    times ``t``): ``ṡ²`` is linear in ``s`` on each interval, so
    ``t(s) = t_k + 2(s − s_k)/(ṡ_k + ṡ(s))`` exactly."""
    k = np.clip(np.searchsorted(s, s_q, side="right") - 1, 0, s.shape[0] - 2)
    f = (s_q - s[k]) / (s[k + 1] - s[k])
    x_q = np.maximum(x[k] + f * (x[k + 1] - x[k]), 0.0)
    den = np.sqrt(np.maximum(x[k], 0.0)) + np.sqrt(x_q)
    with np.errstate(divide="ignore", invalid="ignore"):
        dt = np.where(den > 0, 2.0 * (s_q - s[k]) / den, 0.0)
    return t[k] + dt


@dataclass(frozen=True)
class Clearance:
    """The outcome of the clearance check (JSON ``clearance``).

    ``min`` [m] is the smallest distance of any checked pair at any checked point,
    ``pair`` the two bodies, ``s`` and ``t`` [s] where; ``per_class`` the same for each
    pair class that has pairs (``{"min", "pair", "s", "t"}``); ``required`` is
    ``[planner] clearance``; ``passed`` is ``min ≥ required``. ``points`` and ``pairs``
    count what was checked, ``exact`` the distances computed exactly (the rest were
    bounded away). ``nearest`` is the pair's two nearest points there (on the first
    body, then the second; in the kind's world frame [m], a plane's ``z`` 0; in
    penetration the deepest points), each class's in its ``per_class`` entry too.
    """

    min: float
    pair: tuple[str, str]
    s: float
    t: float | None
    required: float
    passed: bool
    points: int
    pairs: int
    exact: int
    per_class: dict[str, dict[str, Any]]
    nearest: list[list[float]] | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "min": self.min,
            "pair": list(self.pair),
            "s": self.s,
            "t": self.t,
            "required": self.required,
            "passed": self.passed,
            "points": self.points,
            "pairs": self.pairs,
            "exact": self.exact,
            "per_class": self.per_class,
            "nearest": self.nearest,
        }

    def message(self) -> str:
        """The one line of a plan that collides."""
        a, b = self.pair
        return (
            f"{a} and {b} come within {self.min:.4g} m at s={self.s:.4f} (clearance "
            f"{self.required:g} m)"
        )

    def line(self) -> str:
        """One line for the plan summary."""
        a, b = self.pair
        t = "" if self.t is None else f", t={self.t:.3f} s"
        verdict = "ok" if self.passed else "COLLISION"
        return (
            f"smallest {self.min:.4f} m ({a} – {b}) at s={self.s:.4f}{t}, required "
            f"{self.required:g} m: {verdict}; {self.pairs} pairs at {self.points} points"
        )


def check_clearance(
    sc: Scenario, s: np.ndarray, joints: tuple[Any, ...], t: np.ndarray | None
) -> Clearance | None:
    """The clearance along the joint paths ``joints`` (the kind's, at points ``s``
    (M,)); ``t`` (M,) the plan's time there (``None``: no motion). ``None`` where the
    cell has no pair to check."""
    world = sc.kind.collision_world(sc)
    pairs = pairs_of(sc, world.bodies)
    if not pairs.a.size:
        return None
    best: list[tuple] = [(np.inf, -1, 0.0)] * len(CLASSES)
    calls = 0
    order = np.argsort(s, kind="stable")  # neighbours in s bound each other
    for lo in range(0, s.shape[0], CHUNK):
        idx = order[lo : lo + CHUNK]
        part = tuple(_take(jp, idx) for jp in joints)
        placed = world.place(s[idx], part)
        calls += _class_minima(placed, pairs, s[idx], best, sc.planner.clearance)
    per_class = {}
    for c, name in enumerate(CLASSES):
        d, p, s_c = best[c]
        if p >= 0:
            per_class[name] = _entry(d, pairs.name(p), s_c, s, t)
            per_class[name]["nearest"] = _nearest(world, pairs, p, s_c, s, joints)
    top = min(per_class.values(), key=lambda e: e["min"])
    return Clearance(
        min=top["min"],
        pair=(top["pair"][0], top["pair"][1]),
        s=top["s"],
        t=top["t"],
        required=sc.planner.clearance,
        passed=bool(top["min"] >= sc.planner.clearance),
        points=int(s.shape[0]),
        pairs=int(pairs.a.size),
        exact=calls,
        per_class=per_class,
        nearest=top["nearest"],
    )


def _nearest(
    world: Any, pairs: Pairs, p: int, s_c: float, s: np.ndarray, joints: tuple[Any, ...]
) -> list[list[float]]:
    """The pair ``p``'s nearest points at the point ``s_c`` of ``s`` (the kind's
    :meth:`~colift.robots.base.PlacedBodies.witness`), as two ``[x, y, z]``."""
    m = np.flatnonzero(s == s_c)[:1]
    placed = world.place(s[m], tuple(_take(jp, m) for jp in joints))
    w = placed.witness(0, int(pairs.a[p]), int(pairs.b[p]))
    return [[float(v) for v in row] for row in w]


def _entry(
    d: float, pair: tuple[str, str], s_c: float, s: np.ndarray, t: np.ndarray | None
) -> dict[str, Any]:
    m = int(np.flatnonzero(s == s_c)[0])
    return {"min": d, "pair": list(pair), "s": s_c, "t": None if t is None else float(t[m])}


@dataclass(frozen=True)
class _Angles:
    """A joint path's angles alone (all a collision world reads of it)."""

    q: np.ndarray


def _take(jp: Any, idx: np.ndarray) -> _Angles:
    return _Angles(np.asarray(jp.q)[idx])


def with_clearance(
    res: PlanResult, pb: Problem, cache: dict[bytes, Points], check: bool
) -> PlanResult:
    """``res`` with its clearance checked (:mod:`colift.planning.clearance`) at the grid
    points and, where the plan was checked between them, at the check's samples (their
    joint paths from the check's ``cache`` where it holds them): ``collision`` where
    it falls short, unless the plan failed already (then the message says it too)."""
    t0 = time.perf_counter()
    sc = pb.scenario
    s, joints = pb.s, list(pb.joints)
    samples = sc.planner.check_samples if check else 0
    qs = [jp.q for jp in joints]
    if samples > 0 and res.s.shape == pb.s.shape:
        sq = interval_points(pb.s, samples)[0]
        pts = cache.get(sq.tobytes()) or build_points(pb, sq)
        s = np.concatenate([pb.s, sq])
        qs = [np.concatenate([a.q, b.q]) for a, b in zip(pb.joints, pts.joints, strict=True)]
    t = times_at(s, res.s, res.sdot**2, res.t)
    clr = check_clearance(sc, s, tuple(_Angles(q) for q in qs), t)
    timings = dict(res.timings)
    timings["clearance"] = time.perf_counter() - t0
    res = replace(res, clearance=clr, timings=timings)
    if clr is None or clr.passed:
        return res
    if res.status in ("ok", "unchecked"):
        return replace(res, status="collision", message=clr.message())
    return replace(res, message=f"{res.message}; and {clr.message()}")
