"""The motion between grid points, and the check that every limit holds there too.

Collocation enforces the rows at the grid points only. Between them the motion still
exists: on interval ``k = [s_k, s_{k+1}]`` the profile has ``s̈ = u_k`` and
``ṡ²(s) = x_k + 2u_k(s − s_k)`` (linear in ``s``, equal to ``x_{k+1}`` at the right
end), and the arms pass through the exact inverse kinematics of every intermediate
pose. colift defines the internal wrench there as well, so that the motion it checks
is the one it exports and replays:

``F_int(s) = P(s) [(1 − f) F_k⁺ + f F_{k+1}⁻]``, ``f = (s − s_k)/(s_{k+1} − s_k)``,

where ``P(s) = I − W⁺W`` projects onto the internal wrenches at ``s``, ``F_k⁺`` is the
internal wrench the plan uses at node ``k`` (chosen with ``(u_k, x_k)``) and
``F_{k+1}⁻`` the one the strategy chooses at node ``k + 1`` for the interval's own
``s̈``, ``(u_k, x_{k+1})``. For ``none`` and ``fuzzy`` the internal wrench depends on
``s`` only, so ``F_{k+1}⁻ = F_{k+1}``; for ``optimal`` it is the same min-norm choice
as at the nodes, computed once more with the interval's ``s̈``. So the torque may
step at a grid point (where ``s̈`` steps), never inside an interval.

:func:`check_rows` evaluates every row (joint torques and the finite ``[limits]``) at
both ends of every interval and at ``samples`` points inside it, with exact
kinematics at those ``s`` (:func:`~colift.problem.build_points`) and the torques of
the actual motion there by inverse dynamics, and reports the largest
``|value| / limit``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from .. import native
from ..problem.boxes import rate_limits
from ..problem.points import Points, build_points, points_for, points_subset
from ..problem.problem import Problem, build_problem
from .motion import MotionSamples, ends_motion, motion_at, node_rates

__all__ = [
    "ContinuousCheck",
    "MotionSamples",
    "RowRatios",
    "check_rows",
    "check_rows_many",
    "dense_check",
    "interval_points",
    "motion_at",
    "refine_grid",
    "row_ratios",
]


#: a ``[limits]`` value of 0 is checked as this [N or N·m] (the planner's own slack)
ZERO_LIMIT = 1e-6


@dataclass(frozen=True)
class ContinuousCheck:
    """The outcome of the continuous-time check of a plan (JSON ``continuous_check``).

    ``max_ratio`` is the largest ``|value| / limit`` of any row at any checked point
    (grid points, interval ends with the interval's ``s̈``, and ``samples`` points
    inside each interval); ``where_s`` and ``joint`` (the row's label, a joint such as
    ``right.joint1`` or a limit such as ``left.internal_fx``) say where. ``passed`` is
    ``max_ratio ≤ 1 + tolerance``.
    """

    samples: int
    tolerance: float
    max_ratio: float
    where_s: float
    joint: str
    refinements: int
    grid_initial: int
    grid_final: int
    passed: bool
    method: str

    @staticmethod
    def of(
        every: Any, planner: Any, refinements: int, grids: tuple[int, int], method: str
    ) -> tuple[ContinuousCheck, int, int]:
        """The check's outcome from the row ratios ``every`` (``ratio`` (M, R) over the
        checked points, ``s``, ``labels``) under ``planner``'s samples and tolerance;
        also the worst point's and row's indices."""
        i, j = divmod(int(np.argmax(every.ratio)), every.ratio.shape[1])
        worst = float(every.ratio[i, j])
        chk = ContinuousCheck(
            samples=planner.check_samples,
            tolerance=planner.tolerance,
            max_ratio=worst,
            where_s=float(every.s[i]),
            joint=every.labels[j],
            refinements=refinements,
            grid_initial=grids[0],
            grid_final=grids[1],
            passed=bool(worst <= 1.0 + planner.tolerance),
            method=method,
        )
        return chk, i, j

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    def line(self) -> str:
        """One line for the plan summary."""
        verdict = "ok" if self.passed else f"EXCEEDS the limit by more than {self.tolerance:g}"
        grid = (
            f"grid {self.grid_initial}"
            if self.grid_final == self.grid_initial
            else f"grid {self.grid_initial} -> {self.grid_final}"
        )
        return (
            f"between grid points: max |value|/limit {self.max_ratio:.5f} at s={self.where_s:.4f} "
            f"({self.joint}), {verdict}; {self.samples} samples per interval, "
            f"{self.refinements} refinement(s), {grid}"
        )


@dataclass(frozen=True)
class RowRatios:
    """``|value| / limit`` of every row at some points: ``ratio`` (M, R), ``labels`` (R,)."""

    s: np.ndarray
    ratio: np.ndarray
    labels: tuple[str, ...]


def interval_points(s: np.ndarray, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``samples`` points strictly inside each interval, evenly spaced.

    Returns ``(s_q, k_q, f_q)``: the points, the interval of each and its fraction
    ``f = j/(samples + 1)``, ``j = 1 … samples``; (N − 1)·samples each, interval-major.
    """
    f = np.arange(1, samples + 1) / (samples + 1.0)
    k = np.repeat(np.arange(s.shape[0] - 1), samples)
    ff = np.tile(f, s.shape[0] - 1)
    return s[k] + ff * (s[k + 1] - s[k]), k, ff


def row_ratios(
    pb: Problem,
    s: np.ndarray,
    torques: np.ndarray,
    wrenches: np.ndarray,
    internal: np.ndarray,
    qd: np.ndarray | None = None,
    qdd: np.ndarray | None = None,
    limits: bool = True,
) -> RowRatios:
    """``|value| / limit`` of every joint torque, every finite ``[limits]`` row (unless
    ``limits`` is false), and, when ``qd``/``qdd`` are given, every finite joint velocity
    and acceleration limit.

    ``torques``, ``wrenches``, ``internal``, ``qd``, ``qdd`` are (n, M, 3) at the points
    ``s`` (M,).
    """
    sc, ix = pb.scenario, pb.index
    flat = ix.join(list(torques))  # (M, nq)
    labels = list(ix.labels)
    ratio = [np.abs(flat) / pb.limits[None, :]]
    vel, acc = rate_limits(pb)
    for arr, rate, kind in ((qd, vel, "velocity"), (qdd, acc, "acceleration")):
        cols = np.flatnonzero(np.isfinite(rate))
        if arr is None or not cols.size:
            continue
        ratio.append(np.abs(ix.join(list(arr)))[:, cols] / rate[None, cols])
        labels.extend(_rate_labels(ix.labels, tuple(cols.tolist()), kind))
    lim = sc.limits
    fc, mc = ix.force_components, ix.moment_components
    spec = (
        ("internal", internal, "internal_force", fc),
        ("internal", internal, "internal_moment", mc),
        ("grasp", wrenches, "grasp_force", fc),
        ("grasp", wrenches, "grasp_moment", mc),
    )
    for kind, arr, field, comps in spec:
        v = getattr(lim, field)
        if not (limits and np.isfinite(v)):
            continue
        for i, name in enumerate(ix.names):
            for c in comps:
                ratio.append((np.abs(arr[i, :, c]) / max(v, ZERO_LIMIT))[:, None])
                labels.append(f"{name}.{kind}_{ix.components[c]}")
    return RowRatios(s=s, ratio=np.concatenate(ratio, axis=1), labels=tuple(labels))


@lru_cache(maxsize=64)
def _rate_labels(joints: tuple[str, ...], cols: tuple[int, ...], kind: str) -> tuple[str, ...]:
    """``"<joint>.<kind>"`` of the joints ``cols`` (the same at every call of a plan)."""
    return tuple(f"{joints[c]}.{kind}" for c in cols)


#: points per interval where the sampled values suggest a peak between samples
ZOOM_SAMPLES = 24
#: a parabola's peak this far above the largest sample makes the interval a suspect
#: (measured: with tol/4 a peak of 1.001003 hid behind a sample of 1.00089 on `curve`)
PEAK_GAIN = 1e-6


def _peak_suspects(values: np.ndarray, top: np.ndarray, tol: float) -> np.ndarray:
    """Which sampled rows ``values`` (n, P) (one interval's samples of one row each, ends
    included; ``top`` (n,) their largest) hide a higher peak between samples.

    Through every three consecutive samples the parabola is fitted; where it is concave
    and its vertex lies between the outer two, the vertex estimates a peak between
    samples. A suspect is a row where such an estimate exceeds both ``1 + tol/2`` and
    the row's largest sample by more than ``PEAK_GAIN``. (Every triple, not only the one
    around the largest sample: a peak between the last inner sample and the interval's
    end has its largest sample at the end.)
    """
    return _peaks_of_columns(_columns(values), top, tol)


def _peaks_of_columns(cols: np.ndarray, top: np.ndarray, tol: float) -> np.ndarray:
    """:func:`_peak_suspects` of the samples' columns ``cols`` (P, n), contiguous rows."""
    est = np.full(cols.shape[1], -np.inf)
    for a, b, c in zip(cols, cols[1:], cols[2:], strict=False):  # each triple, every row
        curv = a - 2.0 * b + c  # < 0 where concave (equal spacing of the samples)
        with np.errstate(divide="ignore", invalid="ignore"):
            off = (a - c) / (2.0 * curv)  # vertex, in sample spacings from the middle one
            peak = b - (c - a) ** 2 / (8.0 * curv)
        inside = (curv < 0) & (np.abs(off) <= 1.0)
        est = np.maximum(est, np.where(inside, peak, -np.inf))
    return (est > 1.0 + tol / 2) & (est > top + PEAK_GAIN)


def _columns(values: np.ndarray) -> np.ndarray:
    """The columns of ``values`` (n, P) as contiguous rows (P, n): the samples are few,
    the rows many, so the arithmetic runs along the rows."""
    return np.ascontiguousarray(values.T)


#: a row that moves by more than this fraction of its limit between two samples of an
#: interval is resolved with ``ZOOM_SAMPLES`` points there (when it could reach the limit)
ZOOM_STEP = 0.1


def _steep(values: np.ndarray, top: np.ndarray, tol: float) -> np.ndarray:
    """Which sampled rows ``values`` (n, P) (``top`` (n,) their largest) change by more
    than ``ZOOM_STEP`` between neighbouring samples while the largest sample plus that
    change passes ``1 + tol/2``: the samples do not resolve the row there (measured: on
    ``stretch`` at 121 points a torque passes zero and peaks at 1.083 between the last
    inner sample, 0.491, and the interval's end, 0.889; no parabola through the
    samples shows it)."""
    return _steep_of_columns(_columns(values), top, tol)


def _steep_of_columns(cols: np.ndarray, top: np.ndarray, tol: float) -> np.ndarray:
    """:func:`_steep` of the samples' columns ``cols`` (P, n), contiguous rows."""
    step = np.zeros(cols.shape[1])
    for a, b in zip(cols, cols[1:], strict=False):
        step = np.maximum(step, np.abs(b - a))
    return (step > ZOOM_STEP) & (top + step > 1.0 + tol / 2)


def _zoom_intervals(
    values: np.ndarray, tol: float, backend: native.Backend | None = None
) -> np.ndarray:
    """Intervals (N − 1,) whose sampled ratios (N − 1, P, R), ends included, have a row
    that :func:`_peak_suspects` or :func:`_steep` flags (:func:`_zoom_of_parts`)."""
    parts = (np.ascontiguousarray(values[:, 0]), values[:, 1:-1], values[:, -1])
    return _zoom_of_parts(*parts, tol, backend)[0]


#: the most samples inside an interval the compiled zoom takes (its scratch column);
#: more (a denser check than the planner's, :func:`dense_check`) go to numpy
ZOOM_MAX_COMPILED = 64


def _zoom_of_parts(
    first: np.ndarray,
    inner: np.ndarray,
    last: np.ndarray,
    tol: float,
    backend: native.Backend | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_zoom_intervals` of the samples ``[first, *inner, last]`` of each interval
    and row (``first``, ``last`` (N − 1, R), ``inner`` (N − 1, P − 2, R)), without
    stacking them; and the largest sample of each interval and row (N − 1, R).

    Only rows whose largest sample ``top`` in the interval exceeds ``(1 + tol/2)/2`` are
    tested: the ratios are ``≥ 0``, so a step between samples is at most ``top`` (a
    steep row needs ``top + step > 1 + tol/2``), and a concave parabola through three
    samples ``≥ 0`` with its vertex between the outer two peaks at most ``9/8`` of their
    largest (its vertex is within half a spacing of a sample and within two of the
    farthest, which is ``≥ 0``). On a time-optimal plan that leaves about a fifth of the
    rows to test. Compiled (:mod:`colift.native`: the same arithmetic and decisions; up
    to :data:`ZOOM_MAX_COMPILED` samples inside an interval) or in numpy.
    """
    compiled = native.backend(backend, "zoom") == "c" and inner.shape[1] <= ZOOM_MAX_COMPILED
    if compiled and first.shape[0] and first.shape[1]:
        K, R = first.shape
        S = inner.shape[1]
        flags, top = np.empty(K, dtype=np.int64), np.empty((K, R))
        native.kernels().zoom(
            K,
            S,
            R,
            native.f64(first),
            native.f64(inner),
            native.f64(last),
            tol,
            PEAK_GAIN,
            ZOOM_STEP,
            flags,
            top,
        )
        return flags.astype(bool), top
    top = np.maximum(first, last)
    for j in range(inner.shape[1]):
        top = np.maximum(top, inner[:, j])
    ki, ri = np.nonzero(top > 0.5 * (1.0 + tol / 2))
    out = np.zeros(first.shape[0], dtype=bool)
    if ki.size:
        cols = [first[ki, ri], *(inner[ki, j, ri] for j in range(inner.shape[1])), last[ki, ri]]
        c = np.stack(cols)  # (P, n): each sample's column a contiguous row
        t = top[ki, ri]
        out[ki[_peaks_of_columns(c, t, tol) | _steep_of_columns(c, t, tol)]] = True
    return out, top


def check_rows(
    pb: Problem,
    u: np.ndarray,
    x: np.ndarray,
    torques: np.ndarray,
    wrenches: np.ndarray,
    F_int: np.ndarray,
    F_int_end: np.ndarray,
    samples: int,
    tol: float,
    cache: dict[Any, Points] | None = None,
    limits: bool = True,
    arm_memo: dict[Any, Any] | None = None,
) -> tuple[np.ndarray, RowRatios]:
    """Row ratios at the nodes, at every interval's right end (with its ``s̈``) and inside.

    ``torques``, ``wrenches`` (n, N, 3) are the plan's at the nodes; ``F_int`` (N, 3n)
    its internal wrench there and ``F_int_end`` (N − 1, 3n) the one at each interval's
    right end. Inside each interval ``samples`` evenly spaced points are evaluated;
    where they suggest a peak between them (:func:`_zoom_intervals`), the interval is
    sampled again at ``ZOOM_SAMPLES`` points. Returns the worst ratio per interval
    (N − 1,; the left node counts for its interval) and the ratios at every checked
    point. ``cache`` keeps the problems built at the inside points (and each payload's
    panel wrench there) across calls on the same grid (refinement by tightening
    re-checks the same points). ``limits=False``
    leaves out the ``[limits]`` rows (strategies that do not enforce them: ``none``,
    ``fuzzy`` only report them, at the grid points).
    """
    one = [(pb, torques, wrenches)]
    return check_rows_many(one, u, x, F_int, F_int_end, samples, tol, cache, limits, arm_memo)[0]


def check_rows_many(
    payloads: list[tuple[Problem, np.ndarray, np.ndarray]],
    u: np.ndarray,
    x: np.ndarray,
    F_int: np.ndarray,
    F_int_end: np.ndarray,
    samples: int,
    tol: float,
    cache: dict[Any, Points] | None = None,
    limits: bool = True,
    arm_memo: dict[Any, Any] | None = None,
) -> list[tuple[np.ndarray, RowRatios]]:
    """:func:`check_rows` of one motion for several problems (a payload set's: one grid,
    the same rows), each with its node ``torques`` and ``wrenches``: the same answers,
    the search for peaks between samples (:func:`_zoom_of_parts`) done for all at once."""
    got = [
        _sampled(p, u, x, tau, F, F_int, F_int_end, samples, cache, limits, arm_memo)
        for p, tau, F in payloads
    ]
    if samples > 0:
        zoom, top = _zoom_of_parts(
            np.concatenate([g.first for g in got]),
            np.concatenate([g.inner for g in got]),
            np.concatenate([g.last for g in got]),
            tol,
        )
        n = got[0].first.shape[0]
        masks = zoom.reshape(len(got), n)
        pointwise = payloads[0][0].scenario.kind.pointwise
        if cache is not None and pointwise and len(got) > 1 and (masks != masks[0]).any():
            # the payloads zoom into different intervals: the points of all of them
            # made once, each payload's taken from there
            got[0].prepare(np.flatnonzero(masks.any(axis=0)), ZOOM_SAMPLES)
        for i, g in enumerate(got):
            g.zoomed(masks[i], top[i * n : (i + 1) * n])
    return [(g.worst, g.rows()) for g in got]


@dataclass
class _Sampled:
    """One problem's check before the zoom: the ratios at the nodes, the interval ends
    and the samples (``parts``), the worst per interval so far, the samples of each
    interval and row (``first``, ``inner``, ``last``; :func:`_zoom_of_parts`), and how
    to evaluate more points inside intervals (``inside(intervals, m)``)."""

    parts: list[RowRatios]
    worst: np.ndarray
    first: np.ndarray
    inner: np.ndarray
    last: np.ndarray
    inside: Any
    #: ``prepare(intervals, m)``: the points of ``m`` samples in each of ``intervals``
    #: made (and kept in the cache) for :attr:`inside` to take its subsets from
    prepare: Any = None

    def zoomed(self, zoom_mask: np.ndarray, top: np.ndarray) -> None:
        """Take the largest sample per interval, and evaluate the zoomed intervals."""
        self.worst = np.maximum(self.worst, top.max(axis=1))
        zoom = np.flatnonzero(zoom_mask)
        if zoom.size:
            dense = self.inside(zoom, ZOOM_SAMPLES)
            self.worst[zoom] = np.maximum(
                self.worst[zoom], dense.ratio.max(axis=1).reshape(zoom.size, -1).max(axis=1)
            )
            self.parts.append(dense)

    def rows(self) -> RowRatios:
        return RowRatios(
            s=np.concatenate([r.s for r in self.parts]),
            ratio=np.concatenate([r.ratio for r in self.parts], axis=0),
            labels=self.parts[0].labels,
        )


def _sampled(
    pb: Problem,
    u: np.ndarray,
    x: np.ndarray,
    torques: np.ndarray,
    wrenches: np.ndarray,
    F_int: np.ndarray,
    F_int_end: np.ndarray,
    samples: int,
    cache: dict[Any, Any] | None,
    limits: bool,
    arm_memo: dict[Any, Any] | None,
) -> _Sampled:
    """:func:`check_rows` up to the zoom (its arguments)."""
    s = pb.s
    N = s.shape[0]
    qd, qdd, F_nodes = node_rates(pb, u, x, F_int, arm_memo)
    nodes = row_ratios(pb, s, torques, wrenches, F_nodes, qd, qdd, limits)
    end = ends_motion(pb, u, x, F_int_end, arm_memo)
    ends = row_ratios(pb, s[1:], end.torques, end.wrenches, end.internal, end.qd, end.qdd, limits)
    worst = np.maximum(nodes.ratio[:-1].max(axis=1), ends.ratio.max(axis=1))

    def at(ks: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = np.tile(np.arange(1, m + 1) / (m + 1.0), ks.size)
        kq = np.repeat(ks, m)
        return f, kq, s[kq] + f * (s[kq + 1] - s[kq])

    def prepare(ks: np.ndarray, m: int) -> None:
        if cache is None:
            return
        sq = at(ks, m)[2]
        pts = cache.get(sq.tobytes())
        if pts is None:
            pts = cache[sq.tobytes()] = build_points(pb, sq)
        cache[("superset", m)] = (ks, pts)

    def inside(ks: np.ndarray, m: int) -> RowRatios:
        f, kq, sq = at(ks, m)
        key = sq.tobytes()
        pts = None if cache is None else cache.get(key)
        if pts is None:
            pts = _from_superset(cache, ks, m, sq)
        if pts is None:
            pts = build_points(pb, sq)
        if cache is not None:
            cache[key] = pts
        if pts.payload != pb.payload:  # the cache holds another payload's: this one's wrench
            own = None if cache is None else cache.get((key, pb.payload))
            pts = own if own is not None else points_for(pts, pb)
            if cache is not None and own is None:
                cache[(key, pb.payload)] = pts
        mo = motion_at(pts, kq, f, s, u, x, F_int[:-1], F_int_end, arm_memo)
        return row_ratios(pb, sq, mo.torques, mo.wrenches, mo.internal, mo.qd, mo.qdd, limits)

    parts = [nodes, ends]
    if samples <= 0:
        return _Sampled(parts, worst, nodes.ratio[:-1], nodes.ratio[:0], ends.ratio, inside)
    mid = inside(np.arange(N - 1), samples)
    parts.append(mid)
    inner = mid.ratio.reshape(N - 1, samples, mid.ratio.shape[1])
    return _Sampled(parts, worst, nodes.ratio[:-1], inner, ends.ratio, inside, prepare)


def _from_superset(
    cache: dict[Any, Any] | None, ks: np.ndarray, m: int, sq: np.ndarray
) -> Points | None:
    """The points ``sq`` (``m`` samples in each interval ``ks``) taken from the cache's
    points of a superset of intervals (:meth:`_Sampled.prepare`: each point's numbers
    are those made for it alone), or ``None`` where it holds no such superset (of this
    grid: the points' ``s`` must be ``sq``)."""
    got = None if cache is None else cache.get(("superset", m))
    if got is None:
        return None
    sup, pts = got
    pos = np.searchsorted(sup, ks)
    if np.any(pos >= sup.size) or np.any(sup[np.minimum(pos, sup.size - 1)] != ks):
        return None
    idx = (pos[:, None] * m + np.arange(m)[None, :]).reshape(-1)
    if not np.array_equal(pts.s[idx], sq):  # another grid's intervals
        return None
    return points_subset(pts, idx)


def refine_grid(s: np.ndarray, bad: np.ndarray, parts: np.ndarray | int = 2) -> np.ndarray:
    """The grid with each interval ``bad[i]`` cut into ``parts[i]`` equal parts."""
    bad = np.asarray(bad, dtype=int)
    parts = np.broadcast_to(np.asarray(parts, dtype=int), bad.shape)
    new = [s[k] + np.arange(1, p) / p * (s[k + 1] - s[k]) for k, p in zip(bad, parts, strict=True)]
    return np.union1d(s, np.concatenate(new)) if new else s.copy()


def dense_check(res: Any, samples: int) -> tuple[float, float, str]:
    """Re-check a feasible :class:`~colift.planning.result.PlanResult` at ``samples``
    points per interval.

    Rebuilds kinematics and dynamics on the plan's own grid and returns
    ``(max ratio, where s, row label)`` over the nodes, the interval ends and the
    samples: the independent, denser check that the default sampling is verified by.
    The same rows as the plan's check: ``[limits]`` only where the strategy enforced them.
    """
    pb = build_problem(res.scenario, res.s)
    F_int = res.internal.transpose(1, 0, 2).reshape(pb.N, pb.index.nw)
    F_end = res.internal_end.transpose(1, 0, 2).reshape(pb.N - 1, pb.index.nw)
    x = res.sdot**2
    enforced = any(c.get("enforced") for c in res.limit_checks.values())
    _, every = check_rows(
        pb, res.sddot, x, res.torques, res.wrenches, F_int, F_end, samples, np.inf, None, enforced
    )
    i, j = divmod(int(np.argmax(every.ratio)), every.ratio.shape[1])
    return float(every.ratio[i, j]), float(every.s[i]), every.labels[j]
