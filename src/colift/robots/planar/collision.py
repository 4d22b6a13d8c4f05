"""The planar cell's collision world (issue 21): capsules, rectangles and discs in the
vertical plane, distances in closed form.

Every body is a convex polygon of up to four vertices swept by a radius: a link is the
segment between its joints with its ``link_radius`` (a capsule), the panel the
rectangle of ``[object] size`` centred on its COM (without a size, the segment through
its grasp points, as the animation draws it), an obstacle's box a rectangle and its
sphere or cylinder a disc (a point with a radius); the floor is the half-plane above
``y = floor``. The distance of two bodies is that of their polygons (0 where they
overlap) less both radii, so overlapping bodies have a negative distance (at least
minus the radii). Every function works on whole arrays of points at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.path import sample_in_plane
from ...core.shapes import Body
from ..base import Cell
from .schema import LINK_RADIUS_FRACTION
from .spec import Robot

__all__ = ["LINK_RADIUS_FRACTION", "PlanarPlaced", "PlanarWorld", "polygon_distance"]


#: products of cross products below this [m⁴] count as zero (collinear segments)
_EPS2 = 1e-24


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points ``p`` from segments ``ab`` (``(..., 2)`` each; ``a = b`` a point)."""
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    px, py = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1]
    dd = dx * dx + dy * dy
    t = np.clip((px * dx + py * dy) / np.where(dd > 0, dd, 1.0), 0.0, 1.0)
    return np.hypot(px - t * dx, py - t * dy)


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0]
    )


def _inside(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Whether points ``p`` (..., 2) lie in the counter-clockwise quadrilaterals
    ``poly`` (..., 4, 2) (boundary included)."""
    c = np.stack([_cross(poly[..., k, :], poly[..., (k + 1) % 4, :], p) for k in range(4)])
    return np.all(c >= 0, axis=0)


def _edges(n: int) -> list[tuple[int, int]]:
    """The edges of a polygon of ``n`` vertices: a point's one (degenerate), a segment's
    one, a quadrilateral's four."""
    return [(0, 0)] if n == 1 else [(0, 1)] if n == 2 else [(k, (k + 1) % n) for k in range(n)]


def polygon_distance(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Distance of convex polygons ``A`` (..., na, 2) and ``B`` (..., nb, 2), 0 where
    they overlap; a polygon is a point (1 vertex), a segment (2) or a counter-clockwise
    quadrilateral (4, whose inside counts as overlap)."""
    na, nb = A.shape[-2], B.shape[-2]
    d = np.full(A.shape[:-2], np.inf)
    crossing = np.zeros(A.shape[:-2], dtype=bool)
    for i, i1 in _edges(na):
        a0, a1 = A[..., i, :], A[..., i1, :]
        for j, j1 in _edges(nb):
            b0, b1 = B[..., j, :], B[..., j1, :]
            s1, s2 = _cross(a0, a1, b0), _cross(a0, a1, b1)
            s3, s4 = _cross(b0, b1, a0), _cross(b0, b1, a1)
            # a proper crossing (collinear or touching pairs: the distances say 0)
            crossing |= (s1 * s2 < -_EPS2) & (s3 * s4 < -_EPS2)
    for P, Q, nq in ((A, B, nb), (B, A, na)):
        for k in range(P.shape[-2]):
            for j, j1 in _edges(nq):
                d = np.minimum(d, _point_segment(P[..., k, :], Q[..., j, :], Q[..., j1, :]))
    if nb == 4:
        crossing |= _inside(A[..., 0, :], B)
    if na == 4:
        crossing |= _inside(B[..., 0, :], A)
    return np.where(crossing, 0.0, d)


def _nearest_on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    dd = float(d @ d)
    return a + (0.0 if dd <= 0 else float(np.clip((p - a) @ d / dd, 0.0, 1.0))) * d


def polygon_witness(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The nearest points (2, 2) of the convex polygons ``A`` (na, 2) and ``B`` (nb, 2)
    of :func:`polygon_distance`, on ``A`` then on ``B``; where they overlap, one point
    of both twice (where two edges cross, or the vertex inside)."""
    na, nb = A.shape[0], B.shape[0]
    for i, i1 in _edges(na):
        for j, j1 in _edges(nb):
            a0, a1, b0, b1 = A[i], A[i1], B[j], B[j1]
            s1, s2 = _cross(a0, a1, b0), _cross(a0, a1, b1)
            s3, s4 = _cross(b0, b1, a0), _cross(b0, b1, a1)
            if s1 * s2 < -_EPS2 and s3 * s4 < -_EPS2:
                x = a0 + s3 / (s3 - s4) * (a1 - a0)
                return np.array([x, x])
    if nb == 4 and _inside(A[0], B):
        return np.array([A[0], A[0]])
    if na == 4 and _inside(B[0], A):
        return np.array([B[0], B[0]])
    best, out = np.inf, np.array([A[0], B[0]])
    for P, Q, flip in ((A, B, False), (B, A, True)):
        for k in range(P.shape[0]):
            for j, j1 in _edges(Q.shape[0]):
                q = _nearest_on_segment(P[k], Q[j], Q[j1])
                d = float(np.hypot(*(q - P[k])))
                if d < best:
                    best, out = d, np.array([q, P[k]] if flip else [P[k], q])
    return out


def _rectangle(size: tuple[float, ...], centre: np.ndarray) -> np.ndarray:
    """A rectangle's corners (4, 2), counter-clockwise, in its own frame."""
    hx, hy = 0.5 * size[0], 0.5 * size[1]
    return np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]) + centre


def _placed(local: np.ndarray, xy: np.ndarray, th: np.ndarray) -> np.ndarray:
    """Local vertices (4, 2) placed at poses ``(xy (M, 2), θ (M,))``: (M, 4, 2)."""
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    x, y = local[None, :, 0], local[None, :, 1]
    return np.stack([xy[:, None, 0] + c * x - s * y, xy[:, None, 1] + s * x + c * y], axis=-1)


@dataclass(frozen=True)
class PlanarPlaced:
    """The bodies at M points: vertices ``V`` (M, B, 4, 2) (the first ``n`` (B,) of
    each body's: 1, 2 or 4), radii ``r`` (B,), and the floor's index and height
    (``-1``: none)."""

    V: np.ndarray
    r: np.ndarray
    n: np.ndarray
    floor_index: int
    floor: float
    #: :meth:`bounds` are the distances themselves (the check needs no search)
    exact: bool = True

    def _pairs(self, Va: np.ndarray, Vb: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Distances of bodies ``a``, ``b`` (aligned with the last axis but two of the
        vertex arrays ``Va``, ``Vb`` (..., P, 4, 2))."""
        na, nb = self.n[a], self.n[b]
        kinds = set(zip(na.tolist(), nb.tolist(), strict=True))
        if len(kinds) == 1:  # one kind of pair (the arms alone): no regrouping
            ka, kb = kinds.pop()
            out = polygon_distance(Va[..., :ka, :], Vb[..., :kb, :])
        else:
            out = np.empty(Va.shape[:-2])
            for ka, kb in kinds:
                g = np.flatnonzero((na == ka) & (nb == kb))
                out[..., g] = polygon_distance(Va[..., g, :ka, :], Vb[..., g, :kb, :])
        out -= self.r[a] + self.r[b]
        for mine, other, Vo in ((a, b, Vb), (b, a, Va)):
            f = np.flatnonzero(mine == self.floor_index)
            if f.size:  # the half-plane above the floor: the lowest vertex's height
                low = np.take(Vo[..., 1], f, axis=-2).min(axis=-1)  # (…, f)
                out[..., f] = low - self.floor - self.r[other[f]]
        return out

    def bounds(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The distances themselves (K,) (closed form costs less than any bound would)."""
        return self.distance(m, a, b)

    def grid(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The distances of the pairs ``(a[p], b[p])`` at every point, (M, P)."""
        return self._pairs(self.V[:, a], self.V[:, b], a, b)

    def sweep(self, m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
        """The largest move of a vertex (K, B): a rigid motion moves every point of a
        convex polygon by at most what it moves a vertex (the move is affine in the
        point, its length convex), and a radius does not move."""
        return np.linalg.norm(self.V[m1] - self.V[m0], axis=-1).max(axis=-1)

    def pair_steps(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """No tighter bound than the two bodies' :meth:`sweep`: ``inf`` (M − 1, P)."""
        return np.full((max(self.V.shape[0] - 1, 0), a.size), np.inf)

    def witness(self, m: int, a: int, b: int) -> np.ndarray:
        """The nearest points (2, 3) of bodies ``a`` and ``b`` at point ``m``, ``(x, y,
        0)`` each: their polygons' nearest points (:func:`polygon_witness`) moved by
        each radius towards the other; the floor's, below the body's lowest vertex."""
        if self.floor_index in (a, b):
            o = b if a == self.floor_index else a
            V = self.V[m, o, : self.n[o]]
            v = V[int(np.argmin(V[:, 1]))]
            pair = [v - [0.0, self.r[o]], np.array([v[0], self.floor])]
            P = np.array(pair if o == a else pair[::-1])
        else:
            P = polygon_witness(self.V[m, a, : self.n[a]], self.V[m, b, : self.n[b]])
            gap = P[1] - P[0]
            norm = float(np.hypot(*gap))
            if norm > 0:  # (overlapping polygons: one point, no direction to move along)
                P = P + np.outer([1.0, -1.0], gap / norm) * [[self.r[a]], [self.r[b]]]
        return np.column_stack([P, np.zeros(2)])

    def distance(self, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The distances of pairs ``(a[k], b[k])`` at points ``m[k]``, (K,)."""
        B = self.V.shape[1]
        flat = self.V.reshape(-1, 4, 2)  # (a take on one axis gathers faster)
        return self._pairs(np.take(flat, m * B + a, axis=0), np.take(flat, m * B + b, axis=0), a, b)


class PlanarWorld:
    """The bodies of a planar cell and their placement along the path."""

    def __init__(self, cell: Cell) -> None:
        bodies: list[Body] = []
        self._local: list[np.ndarray] = []  # per body: local vertices, or world for fixtures
        self._radius: list[float] = []
        self._n: list[int] = []
        self._carrier: list[tuple[str, int]] = []  # ("link", robot*3+j) "panel" "fixed"
        for i, rob in enumerate(cell.robots):
            radii = link_radii(rob)
            for j in range(len(rob.link_lengths)):
                link = f"link{j + 1}"
                bodies.append(Body(f"{rob.name}.{link}", "arm", i, link, j, j - 1, j == 2, j == 0))
                self._add(np.zeros((4, 2)), radii[j], 2, ("link", 3 * i + j))
        bodies.append(Body("panel", "panel"))
        self._add(_panel_polygon(cell), 0.0, 4 if cell.size is not None else 2, ("panel", 0))
        for ob in cell.obstacles:
            bodies.append(Body(ob.name, "obstacle"))
            th, xy = ob.rpy[2], np.asarray(ob.xyz[:2])
            if ob.shape == "box":
                c, s = np.cos(th), np.sin(th)
                V = _rectangle(ob.size, np.zeros(2)) @ np.array([[c, s], [-s, c]]) + xy
                self._add(V, 0.0, 4, ("fixed", 0))
            else:  # a disc
                self._add(np.tile(xy, (4, 1)), float(ob.radius), 1, ("fixed", 0))
        self.floor_index = -1
        self.floor = 0.0 if cell.floor is None else float(cell.floor)
        if cell.floor is not None:
            self.floor_index = len(bodies)
            bodies.append(Body("floor", "obstacle"))
            self._add(np.zeros((4, 2)), 0.0, 1, ("fixed", 0))
        self.bodies = tuple(bodies)
        self._robots = cell.robots
        self._path = cell.path

    def part(self, k: int) -> tuple[str, int, np.ndarray, int, float]:
        """Body ``k`` as the replay's scene builds it: what carries it (``"link"`` and
        the link's ``robot * 3 + j``, ``"panel"``, ``"fixed"``, ``"floor"``), its
        polygon's ``n`` vertices (4, 2) (a link's: none, it spans its link; the
        panel's in its frame; a fixture's in world) and its radius [m]."""
        what, idx = self._carrier[k]
        if k == self.floor_index:
            what = "floor"
        return what, idx, self._local[k], self._n[k], self._radius[k]

    def _add(self, V: np.ndarray, r: float, n: int, carrier: tuple[str, int]) -> None:
        self._local.append(V)
        self._radius.append(r)
        self._n.append(n)
        self._carrier.append(carrier)

    def place(self, s: np.ndarray, joints: tuple[Any, ...]) -> PlanarPlaced:
        """Every body at the points ``s`` (M,) with the robots' joint paths there."""
        M = np.asarray(s).shape[0]
        X = sample_in_plane(self._path, np.asarray(s, dtype=float)).X
        chains = [_link_segments(rob, jp.q) for rob, jp in zip(self._robots, joints, strict=True)]
        V = np.empty((M, len(self.bodies), 4, 2))
        for k, (what, idx) in enumerate(self._carrier):
            if what == "link":
                p0, p1 = chains[idx // 3][idx % 3]
                V[:, k] = np.stack([p0, p1, p1, p0], axis=1)
            elif what == "panel":
                V[:, k] = _placed(self._local[k], X[:, :2], X[:, 2])
            else:
                V[:, k] = self._local[k]
        r, n = np.array(self._radius), np.array(self._n)
        return PlanarPlaced(V, r, n, self.floor_index, self.floor)


def link_radii(rob: Robot) -> tuple[float, ...]:
    """The links' radii [m]: ``link_radius``, or :data:`LINK_RADIUS_FRACTION` of each length."""
    given_r = getattr(rob, "link_radius", None)
    if given_r is not None:
        return tuple(given_r)
    return tuple(LINK_RADIUS_FRACTION * L for L in rob.link_lengths)


def _link_segments(rob: Robot, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each link's ends along joint angles ``q`` (M, 3): three ``(start, end)`` (M, 2)."""
    p = np.broadcast_to(np.asarray(rob.base, dtype=float), (q.shape[0], 2))
    ang = np.cumsum(q, axis=1)
    out = []
    for j, L in enumerate(rob.link_lengths):
        nxt = p + L * np.stack([np.cos(ang[:, j]), np.sin(ang[:, j])], axis=1)
        out.append((p, nxt))
        p = nxt
    return out


def _panel_polygon(cell: Cell) -> np.ndarray:
    """The panel in its frame (4, 2): the rectangle of ``size`` on the COM, or the
    segment through the grasp points along its ``x``."""
    if cell.size is not None:
        return _rectangle(cell.size, np.asarray(cell.com, dtype=float))
    gx = [r.grasp[0] for r in cell.robots]
    a, b = np.array([min(gx), 0.0]), np.array([max(gx), 0.0])
    return np.stack([a, b, b, a])
