"""The clearance check (issue 21): distances against independent computations, the
pairs it checks, a cell built to collide, the schema, the result file and the CLI.

Oracles: the planar distances are closed forms written here (the clamped solution of
the segment–segment least-squares problem; a point's distance from a box in its own
axes, minimised along the segment); the spatial ones are coal called directly on the
meshes Pinocchio reads from the URDF, placed by Pinocchio's own
``updateGeometryPlacements``.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import paper_dict
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from colift import load_scenario, scenario_from_dict
from colift.cli import main
from colift.core.shapes import Obstacle
from colift.errors import ResultFileError, ScenarioError
from colift.planning.clearance import CLASSES, TIE, check_clearance, pairs_of, times_at
from colift.planning.plan import plan
from colift.problem.problem import build_problem
from colift.results.document import result_to_dict, validate_result
from colift.robots.planar.collision import polygon_distance
from colift.scenario import embedded_names, scenario_to_toml

RNG = np.random.default_rng(21)


# ------------------------------------------------------------------ planar oracles


def _segment_distance(p0, p1, q0, q1) -> float:
    """The distance of segments p0p1 and q0q1: the least-squares problem
    min |p0 + s d1 − q0 − t d2|² over [0, 1]², solved by clamping (Ericson, Real-Time
    Collision Detection, 5.1.9)."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = np.clip((b * f - c * e) / den, 0, 1) if den > 1e-14 else 0.0
    t = (b * s + f) / e
    if t < 0:
        t, s = 0.0, np.clip(-c / a, 0, 1)
    elif t > 1:
        t, s = 1.0, np.clip((b - c) / a, 0, 1)
    return float(np.linalg.norm(p0 + s * d1 - q0 - t * d2))


def _box_segment_distance(centre, half, th, p0, p1) -> float:
    """A segment's distance from a rotated rectangle: a point's distance from an
    axis-aligned box in the box's axes (closed form), minimised along the segment (a
    convex function of the parameter)."""
    c, s = np.cos(th), np.sin(th)
    to_box = np.array([[c, s], [-s, c]])

    def dist(u: float) -> float:
        x = to_box @ (p0 + u * (p1 - p0) - centre)
        return float(np.hypot(*np.maximum(np.abs(x) - half, 0.0)))

    best = minimize_scalar(dist, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12})
    return min(best.fun, dist(0.0), dist(1.0))


def _capsule(p0, p1):
    return np.stack([p0, p1])


def test_capsule_capsule_matches_the_closed_form():
    """Random segments, some crossing, some collinear or parallel: the polygon
    distance (0 where they cross) equals the least-squares oracle."""
    cases = [RNG.normal(size=(4, 2)) for _ in range(300)]
    line = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])  # collinear, apart
    overlap = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [3.0, 0.0]])  # collinear, overlapping
    parallel = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.3], [2.0, 0.3]])
    cases += [line, overlap, parallel]
    A = np.stack([_capsule(c[0], c[1]) for c in cases])
    B = np.stack([_capsule(c[2], c[3]) for c in cases])
    got = polygon_distance(A, B)
    want = np.array([_segment_distance(*c) for c in cases])
    assert np.any(want < 1e-12) and np.any(want > 0.5)  # both kinds of case occur
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert got[-3] == pytest.approx(np.sqrt(2.0), abs=1e-12)  # by hand: (1, 1) to (2, 2)


def test_box_capsule_matches_the_closed_form():
    """A rotated rectangle against random segments (inside, crossing, apart)."""
    got, want = [], []
    for _ in range(150):
        centre, half, th = RNG.normal(size=2), RNG.uniform(0.1, 1.0, 2), RNG.uniform(-3, 3)
        p0, p1 = 1.5 * RNG.normal(size=2), 1.5 * RNG.normal(size=2)
        c, s = np.cos(th), np.sin(th)
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        box = corners @ np.array([[c, s], [-s, c]]) + centre
        got.append(float(polygon_distance(_capsule(p0, p1)[None], box[None])[0]))
        want.append(_box_segment_distance(centre, half, th, p0, p1))
    want_a = np.array(want)
    assert np.any(want_a == 0) and np.any(want_a > 0.3)
    np.testing.assert_allclose(got, want_a, rtol=0, atol=1e-7)


def _planar_cell(**extra):
    d = paper_dict()
    d["grid"] = {"points": 101}
    d.update(extra)
    return scenario_from_dict(d)


def test_planar_world_radii_discs_and_floor_by_hand():
    """At one pose: a link capsule against a disc (centre-to-segment less both radii)
    and the floor (the link's lower end less its radius), computed here from the joint
    angles the problem holds."""
    sc = _planar_cell(
        obstacles=[{"name": "post", "shape": "sphere", "radius": 0.05, "pose": [0.3, 0.4, 0.0]}],
        cell={"floor": -0.1},
    )
    pb = build_problem(sc, np.array([0.0, 0.3]))
    world = sc.kind.collision_world(sc)
    names = [b.name for b in world.bodies]
    placed = world.place(pb.s, pb.joints)
    rob = sc.robots[0]
    q = pb.joints[0].q[1]
    base = np.array(rob.base)
    j1 = base + rob.link_lengths[0] * np.array([np.cos(q[0]), np.sin(q[0])])
    r1 = 0.05 * rob.link_lengths[0]  # the documented default radius
    a = np.array([names.index("left.link1"), names.index("left.link1")])
    b = np.array([names.index("post"), names.index("floor")])
    got = placed.distance(np.array([1, 1]), a, b)
    t = np.clip((np.array([0.3, 0.4]) - base) @ (j1 - base) / ((j1 - base) @ (j1 - base)), 0, 1)
    to_post = np.linalg.norm(base + t * (j1 - base) - np.array([0.3, 0.4])) - r1 - 0.05
    to_floor = min(base[1], j1[1]) + 0.1 - r1
    np.testing.assert_allclose(got, [to_post, to_floor], rtol=0, atol=1e-12)


# ------------------------------------------------------------------ spatial oracle


#: a pipe turned about x and y above the right arm (clear of everything: 2.4 cm or more)
PIPE = Obstacle("pipe", "cylinder", radius=0.03, length=0.6, xyz=(0.3, 0.5, 0.9), rpy=(0.7, 0.4, 0))


@pytest.fixture(scope="module")
def ur5():
    sc = load_scenario("ur5-pair").with_grid(21)
    sc = dataclasses.replace(sc, obstacles=sc.obstacles + (PIPE,))
    pb = build_problem(sc)
    world = sc.kind.collision_world(sc)
    return sc, pb, world, world.place(pb.s, pb.joints)


def _coal_oracle(sc, pb, m: int):
    """Every body's coal geometry and placement at grid point ``m``, built here:
    Pinocchio's own geometry model of each URDF on the loaded arm, its mesh's convex
    hull, ``updateGeometryPlacements``; the panel box at the exported pose; the table
    from its TOML values."""
    import coal
    import pinocchio as pin
    from scipy.spatial.transform import Rotation

    from colift.robots.spatial.robot import robots_share_dir

    share = str(robots_share_dir().parent.parent)
    out = {}
    for i, rob in enumerate(sc.robots):
        arm = rob.arm(sc.gravity)
        gm = pin.buildGeomFromUrdf(arm.model, str(arm.urdf), pin.COLLISION, package_dirs=[share])
        data, gd = arm.model.createData(), pin.GeometryData(gm)
        pin.updateGeometryPlacements(arm.model, data, gm, gd, pb.joints[i].q[m])
        for k, g in enumerate(gm.geometryObjects):
            geo = g.geometry
            mesh = None
            if isinstance(geo, coal.BVHModelBase):
                mesh = geo
                pts = np.asarray(geo.vertices())
                geo = coal.Convex.convexHull(list(pts), False, "")
            link = arm.model.frames[g.parentFrame].name
            T = gd.oMg[k]
            out[f"{rob.name}.{link}"] = (geo, coal.Transform3s(T.rotation, T.translation), mesh)
    pose = sc.kind.panel_pose(sc, pb.s[m : m + 1])[0]  # x y z qw qx qy qz
    R = Rotation.from_quat([*pose[4:], pose[3]]).as_matrix()
    out["panel"] = (coal.Box(*sc.size), coal.Transform3s(R, pose[:3] + R @ sc.com), None)
    table = sc.obstacles[0]
    out["table"] = (coal.Box(*table.size), coal.Transform3s(np.eye(3), np.array(table.xyz)), None)
    Rp = Rotation.from_euler("xyz", PIPE.rpy).as_matrix()  # extrinsic x, y, z: URDF's rpy
    pipe = coal.Cylinder(PIPE.radius, PIPE.length)
    out["pipe"] = (pipe, coal.Transform3s(Rp, np.array(PIPE.xyz)), None)
    floor = coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
    out["floor"] = (floor, coal.Transform3s(), None)
    return out


def test_spatial_distances_match_coal_on_the_urdf_meshes(ur5):
    """Arm–arm, arm–panel, arm–table, self and panel–table pairs at three points: the
    world's distance equals coal's on the hulls of the same meshes, and never exceeds
    coal's distance between the meshes themselves (the hull is conservative)."""
    import coal

    sc, pb, world, placed = ur5
    names = [b.name for b in world.bodies]
    pairs = [
        ("left.forearm_link", "right.forearm_link"),
        ("left.wrist_1_link", "panel"),
        ("right.upper_arm_link", "table"),
        ("left.shoulder_link", "left.wrist_2_link"),
        ("panel", "table"),
        ("right.wrist_1_link", "pipe"),
        ("left.forearm_link", "floor"),
        ("panel", "pipe"),
    ]
    checked = 0
    for m in (0, 10, 20):
        ref = _coal_oracle(sc, pb, m)
        a = np.array([names.index(x) for x, _ in pairs])
        b = np.array([names.index(y) for _, y in pairs])
        got = placed.distance(np.full(len(pairs), m), a, b)
        for (x, y), g in zip(pairs, got, strict=True):
            ga, ta, ma = ref[x]
            gb, tb, mb = ref[y]
            want = coal.distance(ga, ta, gb, tb, coal.DistanceRequest(), coal.DistanceResult())
            assert g == pytest.approx(want, abs=1e-9), (x, y, m)
            if ma is not None and mb is not None and want > 1e-3:
                on_mesh = coal.distance(
                    ma, ta, mb, tb, coal.DistanceRequest(), coal.DistanceResult()
                )
                assert g <= on_mesh + 1e-9
                checked += 1
    assert checked >= 3


def test_broad_phase_bounds_and_minima_equal_brute_force(ur5):
    """Every lower bound is at most the exact distance; the per-class minima of the
    check (branch and bound) equal the brute-force minima over every pair and point."""
    sc, pb, world, placed = ur5
    pairs = pairs_of(sc, world.bodies)
    M, P = pb.N, pairs.a.size
    m = np.repeat(np.arange(M), P)
    exact = placed.distance(m, np.tile(pairs.a, M), np.tile(pairs.b, M)).reshape(M, P)
    lb = placed.bounds(m, np.tile(pairs.a, M), np.tile(pairs.b, M)).reshape(M, P)
    assert np.all(lb <= exact + 1e-9)
    assert np.mean(lb > 0.05) > 0.3  # the bound prunes (it is not -inf everywhere)
    c = check_clearance(sc, pb.s, pb.joints, None)
    for k, name in enumerate(CLASSES):
        cols = pairs.cls == k
        if not cols.any():
            continue
        got, want = c.per_class[name]["min"], exact[:, cols].min()
        assert want <= got <= want + TIE  # exact to TIE (0.1 mm)
        assert got in exact[:, cols]  # a distance computed, not a bound
    assert exact.min() <= c.min <= exact.min() + TIE
    assert c.exact < M * P / 3  # and computes few of them exactly


def test_interval_search_on_a_fine_grid_equals_brute_force(monkeypatch):
    """On 201 points (the coarse-to-fine levels and their interval bounds at work, and
    the pair steps of two links of one arm), each class's minimum against coal at
    every pair and point, to 1 µm (the search's tolerance made that small), and the
    pair steps bound every step of those links."""
    import colift.planning.clearance as clr

    monkeypatch.setattr(clr, "TIE", 1e-6)
    sc = load_scenario("ur5-pair").with_grid(201)
    sc = dataclasses.replace(sc, obstacles=sc.obstacles + (PIPE,))
    pb = build_problem(sc)
    world = sc.kind.collision_world(sc)
    placed = world.place(pb.s, pb.joints)
    pairs = pairs_of(sc, world.bodies)
    M, P = pb.N, pairs.a.size
    m = np.repeat(np.arange(M), P)
    exact = placed.distance(m, np.tile(pairs.a, M), np.tile(pairs.b, M)).reshape(M, P)
    c = check_clearance(sc, pb.s, pb.joints, None)
    for k, name in enumerate(CLASSES):
        cols = pairs.cls == k
        if cols.any():
            want = exact[:, cols].min()
            assert want <= c.per_class[name]["min"] <= want + 1e-6, name
    assert c.exact < M * P / 10  # the intervals closed most of the work
    steps = placed.pair_steps(pairs.a, pairs.b)  # (M - 1, P)
    own = np.isfinite(steps).all(axis=0)
    assert own.any() and np.array_equal(own, pairs.cls == CLASSES.index("arm-self"))
    assert np.all(np.abs(np.diff(exact, axis=0))[:, own] <= steps[:, own] + 1e-9)
    move = placed.sweep(np.arange(M - 1), np.arange(1, M))
    both = move[:, pairs.a] + move[:, pairs.b]
    assert np.mean(steps[:, own] < 0.5 * both[:, own]) > 0.3  # and often much tighter


class _Line:
    """Bodies as points moving on a line (random walks): a pair's distance is
    ``|x_a − x_b| − 0.05``, each body's sweep its own move, bounds the distance less
    a random slack; what the search must find is then plain ``min`` over arrays."""

    exact = False

    def __init__(self, x, slack):
        self.x, self.slack = x, slack

    def distance(self, m, a, b):
        return np.abs(self.x[m, a] - self.x[m, b]) - 0.05

    def bounds(self, m, a, b):
        return self.distance(m, a, b) - self.slack[m, a, b]

    def sweep(self, m0, m1):
        return np.abs(self.x[m1] - self.x[m0])

    def pair_steps(self, a, b):
        return np.full((self.x.shape[0] - 1, a.size), np.inf)


@pytest.mark.parametrize("seed", range(4))
def test_search_finds_each_class_minimum_of_random_walks(monkeypatch, seed):
    """The branch and bound over levels and intervals (with the search's tolerance
    made 1e-12) against ``min`` over every pair and point, on walks with many local
    minima: a bound that closes an interval too early, or a point left unvisited,
    misses one."""
    import colift.planning.clearance as clr
    from colift.core.shapes import Body
    from colift.planning.clearance import Pairs

    monkeypatch.setattr(clr, "TIE", 1e-12)
    rng = np.random.default_rng(seed)
    M, B = 700, 7
    x = np.cumsum(rng.normal(0.0, 0.01, (M, B)), axis=0) + rng.uniform(0, 1, B)
    line = _Line(x, rng.uniform(0.0, 0.2, (M, B, B)))
    a, b = np.triu_indices(B, 1)
    pairs = Pairs(tuple(Body(f"b{k}", "arm") for k in range(B)), a, b, rng.integers(0, 5, a.size))
    best = [(np.inf, -1, 0.0)] * len(CLASSES)
    s = np.linspace(0.0, 1.0, M)
    calls = clr._class_minima(line, pairs, s, best, 0.0)
    d = line.distance(np.repeat(np.arange(M), a.size), np.tile(a, M), np.tile(b, M))
    d = d.reshape(M, a.size)
    for c in range(len(CLASSES)):
        cols = np.flatnonzero(pairs.cls == c)
        if cols.size:
            assert best[c][0] == pytest.approx(d[:, cols].min(), abs=1e-12), c
            m = int(np.flatnonzero(s == best[c][2])[0])
            assert d[m, best[c][1]] == best[c][0]  # the pair and s it names
    assert calls < d.size / 2


@pytest.mark.parametrize("M", [23, 67, 83, 703])
def test_search_visits_every_point_even_the_last_intervals_one_inside(monkeypatch, M):
    """Two bodies far apart on a line but for one point where they dip to 1 cm; each
    point in turn (M − 1 ≡ 2 mod 4: the coarse-to-fine levels end in an interval of
    two steps whose one inner point is the path's last but one, and M = 67 and 83
    leave that interval already at the 64 and 16 strides). The search must report
    the dip wherever it is: ``hi − lo > 2`` in :func:`_open` closes those two-step
    intervals unopened and misses the dip at the point ``M − 2``."""
    import colift.planning.clearance as clr
    from colift.core.shapes import Body
    from colift.planning.clearance import Pairs

    monkeypatch.setattr(clr, "TIE", 1e-12)
    s = np.linspace(0.0, 1.0, M)
    pairs = Pairs((Body("a", "arm"), Body("b", "arm")), np.array([0]), np.array([1]), np.array([0]))
    for k in sorted({0, 1, M // 2, M - 3, M - 2, M - 1} | set(range(M - 6, M))):
        x = np.zeros((M, 2))
        x[:, 1] = 0.5 + 0.1 * s  # 0.45 m to 0.55 m apart (less the 0.05 of _Line) ...
        x[k, 1] = 0.06  # ... but 1 cm at point k: only visiting k finds it
        line = _Line(x, np.zeros((M, 2, 2)))
        best = [(np.inf, -1, 0.0)] * len(CLASSES)
        clr._class_minima(line, pairs, s, best, 0.0)
        assert best[0][0] == pytest.approx(0.01, abs=1e-12), (M, k)
        assert best[0][2] == s[k]


class _ExactLine(_Line):
    """:class:`_Line` whose bounds are its distances (as the planar kind's are)."""

    exact = True


@pytest.mark.parametrize("M", [23, 100])
def test_exact_search_visits_every_point(monkeypatch, M):
    """The search where bounds are distances (the planar kind's), with the dip of
    the test above at each point in turn, made by the pair's second body: a last
    level that skips points (strides ``(3, 2)``) or a bound carried from the level
    before with the wrong sign of the second body's move misses it."""
    import colift.planning.clearance as clr
    from colift.core.shapes import Body
    from colift.planning.clearance import Pairs

    monkeypatch.setattr(clr, "TIE", 1e-12)
    s = np.linspace(0.0, 1.0, M)
    pairs = Pairs((Body("a", "arm"), Body("b", "arm")), np.array([0]), np.array([1]), np.array([0]))
    for k in range(M):
        x = np.zeros((M, 2))
        x[:, 1] = 0.5 + 0.1 * s
        x[k, 1] = 0.06
        best = [(np.inf, -1, 0.0)] * len(CLASSES)
        clr._class_minima(_ExactLine(x, np.zeros((M, 2, 2))), pairs, s, best, 0.0)
        assert best[0][0] == pytest.approx(0.01, abs=1e-12) and best[0][2] == s[k], (M, k)


def test_allowed_contacts_match_either_way_round():
    """``allowed_contacts`` names a pair in either order: ``[post, link2]`` leaves
    out the same pairs as ``[link2, post]`` (the link's body comes first in the
    world), and only those."""
    sc = _colliding()
    world = sc.kind.collision_world(sc)

    def names(contacts):
        p = pairs_of(sc.with_planner(allowed_contacts=contacts), world.bodies)
        return {frozenset(p.name(k)) for k in range(p.a.size)}

    every = names(())
    gone = {frozenset({"left.link2", "post"}), frozenset({"right.link2", "post"})}
    assert gone <= every
    assert names((("link2", "post"),)) == every - gone
    assert names((("post", "link2"),)) == every - gone
    assert names((("post", "left.link2"),)) == every - {frozenset({"left.link2", "post"})}


def test_passed_means_at_least_the_required_clearance():
    """A plan whose smallest distance equals ``[planner] clearance`` passes (``min ≥
    required``); one a hair above it does not."""
    sc = _planar_cell()
    pb = build_problem(sc, np.linspace(0, 1, 21))
    c = check_clearance(sc, pb.s, pb.joints, None)
    at = check_clearance(sc.with_planner(clearance=c.min), pb.s, pb.joints, None)
    assert at.min == c.min and at.passed
    above = sc.with_planner(clearance=float(np.nextafter(c.min, np.inf)))
    assert not check_clearance(above, pb.s, pb.joints, None).passed


def test_nearest_points_lie_on_their_bodies_at_the_distance(ur5):
    """Each class's nearest points (coal's): apart by its distance, and each on its
    own body (a point there is within 1 µm of it, by coal's distance of a tiny sphere
    placed at the point, a query apart from the pair's)."""
    import coal

    sc, pb, world, placed = ur5
    c = check_clearance(sc, pb.s, pb.joints, None)
    names = [b.name for b in world.bodies]
    assert (
        c.nearest == c.per_class[min(c.per_class, key=lambda k: c.per_class[k]["min"])]["nearest"]
    )
    for entry in c.per_class.values():
        P = np.array(entry["nearest"])
        assert np.linalg.norm(P[1] - P[0]) == pytest.approx(abs(entry["min"]), abs=1e-6)
        m = int(np.flatnonzero(pb.s == entry["s"])[0])
        for point, name in zip(P, entry["pair"], strict=True):
            k = names.index(name)
            tf, dot = coal.Transform3s(), coal.Transform3s()
            tf.setRotation(placed.R[m, k])
            tf.setTranslation(placed.p[m, k])
            dot.setTranslation(point)
            d = coal.distance(
                placed.geometry[k],
                tf,
                coal.Sphere(1e-9),
                dot,
                coal.DistanceRequest(),
                coal.DistanceResult(),
            )
            assert abs(d) < 1e-6, (name, d)


def test_planar_nearest_points_by_the_closed_form():
    """A planar cell's nearest points: apart by the distance, each at its body's radius
    from the body's polygon (the closed-form distance), the floor's on ``y = floor``."""
    sc = _planar_cell(
        obstacles=[{"name": "bench", "shape": "box", "size": [0.6, 0.3], "pose": [1.2, 0.5, 0.2]}],
        cell={"floor": -0.05},
    )
    pb = build_problem(sc, np.linspace(0, 1, 101))
    world = sc.kind.collision_world(sc)
    placed = world.place(pb.s, pb.joints)
    c = check_clearance(sc, pb.s, pb.joints, None)
    names = [b.name for b in world.bodies]
    for entry in c.per_class.values():
        P = np.array(entry["nearest"])
        assert np.all(P[:, 2] == 0.0)
        assert np.hypot(*(P[1, :2] - P[0, :2])) == pytest.approx(abs(entry["min"]), abs=1e-9)
        m = int(np.flatnonzero(pb.s == entry["s"])[0])
        for point, name in zip(P, entry["pair"], strict=True):
            k = names.index(name)
            if name == "floor":
                assert point[1] == pytest.approx(-0.05)
                continue
            poly = placed.V[m, k, : placed.n[k]][None]
            d = polygon_distance(point[None, None, :2], poly)[0]
            assert d == pytest.approx(placed.r[k], abs=1e-9), name


def test_a_coarse_search_still_gets_the_verdict_right(ur5, monkeypatch):
    """With a search tolerance (5 cm) far coarser than the margin, a plan whose true
    smallest distance is below the required clearance is still not passed."""
    import colift.planning.clearance as clr

    sc, pb, world, placed = ur5
    pairs = pairs_of(sc, world.bodies)
    M, P = pb.N, pairs.a.size
    m = np.repeat(np.arange(M), P)
    true_min = placed.distance(m, np.tile(pairs.a, M), np.tile(pairs.b, M)).min()
    monkeypatch.setattr(clr, "TIE", 0.05)
    # with no clearance required, the coarse search stops above the true minimum ...
    loose = check_clearance(sc.with_planner(clearance=0.0), pb.s, pb.joints, None)
    assert loose.min > true_min + 1e-4
    # ... but a clearance between the two is found violated all the same
    strict = sc.with_planner(clearance=float(0.5 * (true_min + loose.min)))
    c = check_clearance(strict, pb.s, pb.joints, None)
    assert not c.passed and c.min < strict.planner.clearance


def test_planar_search_equals_every_distance():
    """The planar search (grid points, then the samples the sweep bounds cannot clear)
    against every pair at every point, with a rectangle, a disc and a floor."""
    sc = _planar_cell(
        obstacles=[
            {"name": "bench", "shape": "box", "size": [0.6, 0.3], "pose": [1.2, 0.5, 0.2]},
            {"name": "post", "shape": "sphere", "radius": 0.05, "pose": [0.6, 1.5, 0.0]},
        ],
        cell={"floor": -0.05},
    )
    pb = build_problem(sc, np.linspace(0, 1, 301))
    world = sc.kind.collision_world(sc)
    pairs = pairs_of(sc, world.bodies)
    full = world.place(pb.s, pb.joints).grid(pairs.a, pairs.b)  # (M, P): every distance
    c = check_clearance(sc, pb.s, pb.joints, None)
    assert c.exact < full.size  # the search skipped some
    for k, name in enumerate(CLASSES):
        want = full[:, pairs.cls == k].min()
        assert want <= c.per_class[name]["min"] <= want + TIE, name


def test_rpy_matrix_is_urdf_convention():
    from scipy.spatial.transform import Rotation

    from colift.core.shapes import rpy_matrix

    for rpy in RNG.uniform(-3, 3, (20, 3)):
        want = Rotation.from_euler("xyz", rpy).as_matrix()  # Rz(y) Ry(p) Rx(r)
        np.testing.assert_allclose(rpy_matrix(rpy), want, rtol=0, atol=1e-14)


def test_a_planar_obstacle_off_the_plane_is_refused():
    sc = _planar_cell()
    ball = Obstacle("ball", "sphere", radius=0.1, xyz=(1.0, 1.0, 0.5))
    with pytest.raises(ScenarioError, match="give a pose it can hold") as ei:
        dataclasses.replace(sc, obstacles=(ball,))
    assert ei.value.field == "obstacles[0].pose"


def test_default_pairs_leave_out_adjacent_grasping_and_standing_links(ur5):
    sc, _, world, _ = ur5
    pairs = pairs_of(sc, world.bodies)
    got = {frozenset(pairs.name(p)) for p in range(pairs.a.size)}
    assert frozenset({"left.wrist_3_link", "left.ee_link"}) not in got  # one joint
    assert frozenset({"left.upper_arm_link", "left.forearm_link"}) not in got  # adjacent
    assert frozenset({"left.wrist_3_link", "panel"}) not in got  # holds the panel
    assert frozenset({"left.base_link", "floor"}) not in got  # stands on it
    assert frozenset({"left.shoulder_link", "left.forearm_link"}) in got
    assert frozenset({"left.wrist_2_link", "panel"}) in got
    assert frozenset({"left.base_link", "right.base_link"}) in got
    assert frozenset({"panel", "table"}) in got and frozenset({"table", "floor"}) not in got
    # a base link stands on the floor, not on the table; a moving link meets the floor
    assert frozenset({"left.base_link", "table"}) in got
    assert frozenset({"left.shoulder_link", "floor"}) in got


# ------------------------------------------------------------------ a cell built to collide

S_HIT = 0.5


def _colliding():
    """The paper cell with a small disc on the left arm's second link at s = 0.5 (the
    link's midpoint there, from its joint angles)."""
    sc = _planar_cell()
    pb = build_problem(sc, np.array([S_HIT]))
    rob, q = sc.robots[0], pb.joints[0].q[0]
    ang = np.cumsum(q)
    j1 = np.array(rob.base) + rob.link_lengths[0] * np.array([np.cos(ang[0]), np.sin(ang[0])])
    mid = j1 + 0.5 * rob.link_lengths[1] * np.array([np.cos(ang[1]), np.sin(ang[1])])
    disc = Obstacle("post", "sphere", radius=0.01, xyz=(mid[0], mid[1], 0.0))
    return dataclasses.replace(sc, obstacles=(disc,))


def test_an_arm_sweeping_through_an_obstacle_collides_there():
    sc = _colliding()
    res = plan(sc)
    assert res.status == "collision"
    c = res.clearance
    assert c.pair == ("left.link2", "post")
    step = 1.0 / (sc.grid_points - 1)
    assert abs(c.s - S_HIT) <= step
    # the disc's centre on the link: the distance is minus both radii
    assert c.min == pytest.approx(-(0.05 * sc.robots[0].link_lengths[1] + 0.01), abs=1e-3)
    assert "left.link2 and post" in res.message and f"s={c.s:.4f}" in res.message
    assert res.traversal_time is not None and 0 < c.t < res.traversal_time
    # allowing the pair leaves the next nearest, which is clear
    ok = plan(sc.with_planner(allowed_contacts=(("link2", "post"),)))
    assert ok.status == "ok" and ok.clearance.passed and ok.clearance.pair != c.pair
    # without the continuous-time check: the grid points alone, and the same verdict
    nodes = plan(sc, check=False)
    assert nodes.status == "collision" and nodes.clearance.points == sc.grid_points
    assert abs(nodes.clearance.s - S_HIT) <= step


def test_collision_in_the_result_file_and_the_cli(tmp_path, capsys):
    sc = _colliding()
    src = tmp_path / "hit.toml"
    src.write_text(scenario_to_toml(sc))
    out = tmp_path / "hit.json"
    assert main(["plan", str(src), "--output", str(out)]) == 1
    text = capsys.readouterr().out
    assert "status          collision — left.link2 and post come within" in text
    assert "clearance       smallest" in text and "COLLISION" in text
    doc = json.loads(out.read_text())
    validate_result(doc)
    assert doc["status"] == "collision" and doc["clearance"]["pair"] == ["left.link2", "post"]
    assert set(doc["clearance"]["per_class"]) == set(CLASSES)
    edited = dict(doc, status="ok")
    with pytest.raises(ResultFileError, match="clearance.min"):
        validate_result(edited)
    with pytest.raises(ResultFileError, match="clearance: null"):
        validate_result(dict(doc, clearance=None))
    far = json.loads(json.dumps(doc))
    far["clearance"]["nearest"][1][0] += 0.5  # the points moved apart
    with pytest.raises(ResultFileError, match=r"clearance\.nearest: the points are"):
        validate_result(far)
    far["clearance"]["nearest"] = [[0.0, 0.0]]
    with pytest.raises(ResultFileError, match=r"clearance\.nearest: expected two points"):
        validate_result(far)
    assert main(["plan", str(src), "--no-collision-check"]) == 0
    assert "clearance       not checked" in capsys.readouterr().out


def test_an_ok_plan_with_a_clearance_below_the_limit_is_refused():
    res = plan(_planar_cell())
    doc = result_to_dict(res)
    validate_result(doc)
    assert doc["clearance"]["min"] == res.clearance.min > 0.01
    doc["clearance"]["min"] = doc["clearance"]["per_class"]["arm-panel"]["min"] = 0.001
    with pytest.raises(ResultFileError, match="below"):
        validate_result(doc)


def test_times_at_integrates_the_profile():
    """``t(s)`` inside an interval of linear ``ṡ²`` against quadrature of ``1/ṡ``."""
    s = np.array([0.0, 0.4, 1.0])
    x = np.array([0.0, 2.0, 0.5])
    t = np.array([0.0, quad(lambda v: 1 / np.sqrt(5 * v), 0, 0.4)[0]])
    t = np.append(t, t[1] + quad(lambda v: 1 / np.sqrt(2 - 2.5 * (v - 0.4)), 0.4, 1.0)[0])
    q = np.array([0.1, 0.4, 0.7, 1.0])
    want = [quad(lambda v: 1 / np.sqrt(5 * v), 0, 0.1)[0], t[1]]
    want += [t[1] + quad(lambda v: 1 / np.sqrt(2 - 2.5 * (v - 0.4)), 0.4, 0.7)[0], t[2]]
    np.testing.assert_allclose(times_at(q, s, x, t), want, rtol=1e-9)


def test_embedded_scenarios_are_clear():
    """Every embedded scenario whose clearance is checked clears 1 cm (the smallest
    distances are in docs/results.md); stretch says why it is not checked."""
    for name in embedded_names():
        sc = load_scenario(name)
        if name == "stretch":
            assert not sc.planner.collision_check
            continue
        pb = build_problem(sc.with_grid(51))
        c = check_clearance(pb.scenario, pb.s, pb.joints, None)
        assert c.passed and c.min >= 0.01, (name, c.line())
    for name in ("ur5-pair", "ur10-trio", "panda-pair"):
        sc = load_scenario(name)
        assert [o.name for o in sc.obstacles] == ["table"] and sc.floor == 0.0


# ------------------------------------------------------------------ schema


def test_obstacles_floor_and_radii_round_trip():
    d = paper_dict()
    d["object"]["size"] = [1.2, 0.05]
    d["robots"][0]["link_radius"] = [0.1, 0.08, 0.02]
    d["cell"] = {"floor": -0.2}
    d["obstacles"] = [
        {"name": "bench", "shape": "box", "size": [0.4, 0.3], "pose": [1.2, 0.5, 0.1]},
        {"name": "post", "shape": "cylinder", "radius": 0.05, "pose": [2.0, 0.2, 0.0]},
    ]
    d["planner"] = {"clearance": 0.02, "allowed_contacts": [["left.link1", "bench"]]}
    sc = scenario_from_dict(d)
    assert sc.robots[1].link_radius == pytest.approx((0.08, 0.07, 0.0125))  # 5 % default
    assert sc.obstacles[0].transform[:2, 3].tolist() == [1.2, 0.5]
    import tomllib

    again = scenario_from_dict(tomllib.loads(scenario_to_toml(sc)))
    assert again == sc and again.obstacles == sc.obstacles and again.floor == -0.2
    assert again.planner.allowed_contacts == (("left.link1", "bench"),)


def test_spatial_obstacles_round_trip():
    import tomllib

    sc = load_scenario("ur5-pair")
    extra = (
        Obstacle("ball", "sphere", radius=0.1, xyz=(1.0, 1.0, 1.0)),
        Obstacle("pipe", "cylinder", radius=0.02, length=0.5, xyz=(0, 1, 0), rpy=(0.3, 0, 0)),
    )
    sc = dataclasses.replace(sc, obstacles=sc.obstacles + extra)
    again = scenario_from_dict(tomllib.loads(scenario_to_toml(sc)))
    assert again.obstacles == sc.obstacles and again.floor == 0.0


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"shape": "cone"}, "obstacles[0].shape", "must be one of box, cylinder, sphere"),
        ({"shape": "box", "size": None}, "obstacles[0].size", "missing"),
        ({"length": 0.3}, "obstacles[0].length", "has no length"),
        ({"radius": -1.0}, "obstacles[0].radius", "must be positive"),
        ({"name": "panel"}, "obstacles[0].name", "the check's own body"),
        ({"name": "left"}, "obstacles.name", "a robot's name"),
        ({"pose": [1.0, 2.0]}, "obstacles[0].pose", "expected 3 values"),
    ],
)
def test_bad_obstacles_name_the_field(change, field, words):
    d = paper_dict()
    ob = {"name": "post", "shape": "cylinder", "radius": 0.05, "pose": [2.0, 0.2, 0.0]}
    ob.update(change)
    d["obstacles"] = [{k: v for k, v in ob.items() if v is not None}]
    with pytest.raises(ScenarioError, match=words) as ei:
        scenario_from_dict(d)
    assert ei.value.field == field


def test_bad_contacts_and_clearance_name_the_field():
    d = paper_dict()
    d["planner"] = {"allowed_contacts": [["left.link9", "panel"]]}
    with pytest.raises(ScenarioError, match="'left.link9' names no body") as ei:
        scenario_from_dict(d)
    assert ei.value.field == "planner.allowed_contacts[0]"
    d["planner"] = {"allowed_contacts": [["panel"]]}
    with pytest.raises(ScenarioError, match="a pair of names"):
        scenario_from_dict(d)
    d["planner"] = {"clearance": -0.1}
    with pytest.raises(ScenarioError, match="planner.clearance"):
        scenario_from_dict(d)
    d = paper_dict()
    d["obstacles"] = [{"name": "a", "shape": "sphere", "radius": 1, "pose": [0, 0, 0]}] * 2
    with pytest.raises(ScenarioError, match="another obstacle's name"):
        scenario_from_dict(d)
    d = paper_dict()
    d["cell"] = {"floor": "low"}
    with pytest.raises(ScenarioError, match="cell.floor"):
        scenario_from_dict(d)


def test_the_clearance_figure_draws_what_the_check_found():
    """The figure recomputes the distances at the check's points: each class's curve
    has the result's minimum (to the search's 0.1 mm), the collision where it was found,
    the required clearance as a line, and labelled axes with units."""
    import matplotlib.pyplot as plt

    from colift.output.plot_clearance import clearance_profile, fig_clearance

    res = plan(_colliding())
    doc = result_to_dict(res)
    s, curves = clearance_profile(doc)
    assert s.size == res.clearance.points and np.all(np.diff(s) >= 0)
    assert set(curves) == set(doc["clearance"]["per_class"])
    for name, d in curves.items():
        want = doc["clearance"]["per_class"][name]["min"]
        assert d.min() <= want <= d.min() + TIE, name
    hit = curves["arm-obstacle"]
    assert abs(s[np.argmin(hit)] - S_HIT) <= 1.0 / (res.scenario.grid_points - 1)
    fig = fig_clearance(doc)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "path parameter s [-]" and "[m]" in ax.get_ylabel()
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert [ln.get_ydata()[0] for ln in dashed] == [res.scenario.planner.clearance]
    plt.close(fig)


def test_a_collision_mesh_that_cannot_be_read_is_refused_before_planning(tmp_path):
    import tomllib

    from colift.errors import RobotModelError
    from colift.robots.spatial.robot import model_path

    ur5 = model_path("ur5").read_text()
    bad = tmp_path / "ur5.urdf"
    bad.write_text(ur5.replace("meshes/ur5/collision/forearm.stl", "meshes/gone.stl"))
    d = tomllib.loads(scenario_to_toml(load_scenario("ur5-pair")))
    for r in d["robots"]:
        r.pop("model")
        r["urdf"] = str(bad)
    sc = scenario_from_dict(d).with_grid(11)
    with pytest.raises(RobotModelError, match="cannot read the collision geometry") as ei:
        plan(sc)
    assert ei.value.field == "robots['left'].urdf" and "collision_check = false" in str(ei.value)
    assert plan(sc.with_planner(collision_check=False)).clearance is None


def test_a_plan_over_a_limit_keeps_its_status_and_names_the_collision_too():
    """``stretch`` on a coarse uniform grid exceeds a torque limit between grid points,
    and its arms cross in the plane: the status stays ``limits_exceeded`` (the worse
    failure is not hidden) and the message adds the collision."""
    sc = load_scenario("stretch").with_planner(collision_check=True, refine=False)
    res = plan(sc.with_grid(121))
    assert res.status == "limits_exceeded"
    assert not res.clearance.passed and res.clearance.min < 0
    assert "needs" in res.message and "; and left.link1 and right.link2 come within" in (
        res.message
    )
    validate_result(result_to_dict(res))


def test_edited_clearance_fields_are_refused():
    doc = result_to_dict(plan(_planar_cell()))
    per = doc["clearance"]["per_class"]
    smallest = min(per, key=lambda k: per[k]["min"])
    edited = json.loads(json.dumps(doc))
    edited["clearance"]["min"] += 0.05  # no longer the smallest of per_class
    with pytest.raises(ResultFileError, match="not the smallest of per_class"):
        validate_result(edited)
    edited = json.loads(json.dumps(doc))
    edited["clearance"]["required"] = 0.001
    with pytest.raises(ResultFileError, match="planner.clearance"):
        validate_result(edited)
    edited = json.loads(json.dumps(doc))
    edited["clearance"]["s"] = 1.5
    with pytest.raises(ResultFileError, match=r"clearance.s: must be in \[0, 1\]"):
        validate_result(edited)
    edited = json.loads(json.dumps(doc))
    edited["clearance"]["pair"] = [smallest]
    with pytest.raises(ResultFileError, match="clearance.pair"):
        validate_result(edited)


def test_adjacency_either_way_round():
    from colift.core.shapes import Body

    l1 = Body("a.l1", "arm", 0, "l1", joint=1, parent=0)
    l2 = Body("a.l2", "arm", 0, "l2", joint=2, parent=1)
    l2b = Body("a.l2#2", "arm", 0, "l2", joint=2, parent=1)
    l3 = Body("a.l3", "arm", 0, "l3", joint=3, parent=2)
    other = Body("b.l2", "arm", 1, "l2", joint=2, parent=1)
    assert l1.adjacent(l2) and l2.adjacent(l1) and l2.adjacent(l2b)
    assert not l1.adjacent(l3) and not l3.adjacent(l1)
    assert not l2.adjacent(other) and not Body("panel", "panel").adjacent(l1)


def test_the_closest_pair_is_drawn_in_the_animation_at_its_frame(monkeypatch):
    """The GIF draws the result's nearest points and their distance on the frame(s)
    nearest the clearance's ``t`` (frame ``k`` shows ``min(k d, T)`` at ``slow = 1``)
    and on no other: a line in the mark's colour there, none on the first frame (the
    encoder merges the identical frames of the final hold, so the drawn frames are
    counted at the stage)."""
    import io

    from PIL import Image

    from colift.output.animate import animation_gif
    from colift.robots.planar import views

    doc = result_to_dict(plan(_planar_cell()))
    c = doc["clearance"]
    calls = []
    original = views.PlanarStage.mark

    def spy(self, points, label):
        calls.append((points, label))
        return original(self, points, label)

    monkeypatch.setattr(views.PlanarStage, "mark", spy)
    gif = Image.open(io.BytesIO(animation_gif(doc, fps=10, hold=0.2, slow=1)))
    T, d = doc["traversal_time"], 0.1
    n = int(np.floor((T + 0.2) / d + 1e-9)) + 1
    times = np.minimum(d * np.arange(n), T)
    want = np.abs(times - c["t"]) <= np.abs(times - c["t"]).min() + 1e-9
    got = np.array([p is not None for p, _ in calls])
    assert len(calls) == n and np.array_equal(got, want)
    for p, label in calls:
        if p is not None:
            np.testing.assert_array_equal(p, c["nearest"])
            assert f"{1000 * c['min']:.1f} mm" in label and c["pair"][0] in label
    assert not want[0]
    # the GIF's frame of the first marked one (before it, distinct frames one each)
    k = min(int(np.flatnonzero(want)[0]), gif.n_frames - 1)

    def magenta(i):
        gif.seek(i)
        rgb = np.asarray(gif.convert("RGB"), dtype=int)
        return int((np.abs(rgb - [0xE6, 0x00, 0x7E]).max(axis=-1) < 40).sum())

    assert magenta(k) > 20 and magenta(0) == 0


def test_the_closest_pair_is_drawn_mid_motion_in_a_spatial_gif():
    """On ``ur5-pair`` the closest pair occurs before the end: its frame (the one
    nearest ``t``) shows the mark's colour (the clip's palette holds it), the first
    frame and the one before it do not."""
    import io

    from PIL import Image

    from colift.output.animate import animation_gif

    doc = result_to_dict(plan(load_scenario("ur5-pair").with_grid(31), "none"))
    t, T, d = doc["clearance"]["t"], doc["traversal_time"], 0.1
    k = int(np.argmin(np.abs(np.minimum(d * np.arange(int(T / d) + 3), T) - t)))
    assert 1 <= k and k * d < T  # mid-motion, not on the final hold
    gif = Image.open(io.BytesIO(animation_gif(doc, fps=10, hold=0.2, slow=1)))

    def marked(i):
        gif.seek(i)
        rgb = np.asarray(gif.convert("RGB"), dtype=int)
        return int((np.abs(rgb - [0xE6, 0x00, 0x7E]).max(axis=-1) < 40).sum())

    assert marked(k) > 50 and marked(0) == 0 and marked(k - 1) == 0
