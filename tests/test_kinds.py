"""The contract every robot kind honours (docs/architecture.md), one test per method,
parametrised over the registry: a new kind is held to the same checks by adding one
embedded scenario of it to ``SCENARIOS``.

Expected values come from identities and finite differences, never from the kind itself.
"""

from __future__ import annotations

import tomllib
from importlib import resources

import numpy as np
import pytest

from colift import load_scenario
from colift.core.arrays import grid
from colift.layout import WRENCH_COMPONENTS
from colift.robots.registry import KINDS, kind_for_table, kind_of

#: an embedded scenario of every kind
SCENARIOS = {"planar": "paper", "spatial": "ur5-pair"}


def test_every_kind_has_a_scenario() -> None:
    assert set(SCENARIOS) == set(KINDS)


@pytest.fixture(scope="module", params=sorted(KINDS))
def case(request):
    name = request.param
    sc = load_scenario(SCENARIOS[name]).with_grid(41)
    return KINDS[name], sc


def test_the_registry_finds_the_kind(case) -> None:
    kind, sc = case
    assert all(kind_of(r) is kind for r in sc.robots)
    assert sc.kind is kind
    raw = tomllib.loads(
        resources.files("colift.scenarios").joinpath(f"{SCENARIOS[kind.name]}.toml").read_text()
    )
    for table in raw["robots"]:
        assert kind_for_table(table) is kind
        others = [k for k in KINDS.values() if k is not kind]
        assert not any(k.owns(table) for k in others)


def test_index_matches_the_wrench_space(case) -> None:
    kind, sc = case
    ix = kind.index(sc.robots)
    assert ix.w == kind.w and ix.n == len(sc.robots)
    assert kind.w in WRENCH_COMPONENTS


def _sample(kind, sc, s):
    s_out, ps, joints = kind.sample(sc, np.asarray(s, dtype=float))
    return s_out, ps, joints


def test_sample_shapes_and_derivatives_by_finite_differences(case) -> None:
    """q′ and q″ of ``sample`` against central differences of its own q (an
    independent estimate: a wrong sign or a dropped J̇q′ term fails)."""
    kind, sc = case
    s = np.linspace(0.2, 0.8, 7)
    h = 1e-5
    _, _, j0 = _sample(kind, sc, s)
    _, _, jp = _sample(kind, sc, s + h)
    _, _, jm = _sample(kind, sc, s - h)
    ix = kind.index(sc.robots)
    for i, jp0 in enumerate(j0):
        nj = ix.dofs[i]
        assert jp0.q.shape == jp0.dq.shape == jp0.ddq.shape == (s.size, nj)
        assert jp0.J.shape == (s.size, kind.w, nj)
        dq_fd = (jp[i].q - jm[i].q) / (2 * h)
        ddq_fd = (jp[i].q - 2 * jp0.q + jm[i].q) / (h * h)
        np.testing.assert_allclose(jp0.dq, dq_fd, rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(jp0.ddq, ddq_fd, rtol=1e-3, atol=2e-3)


def test_sample_near_a_grid_gives_the_same_joint_path(case) -> None:
    """Seeding from a nearby grid (``near``) lands on the same branch as the
    continuation from ``q_init``."""
    kind, sc = case

    class Near:
        def __init__(self, s, joints):
            self.s, self.joints = s, joints

    g = grid(41)
    _, _, jg = _sample(kind, sc, g)
    s = np.linspace(0.013, 0.987, 9)
    _, _, free = _sample(kind, sc, s)
    _, _, seeded = kind.sample(sc, s, Near(g, jg))
    for a, b in zip(free, seeded, strict=True):
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-9)


def test_grasp_map_identities(case) -> None:
    """W W⁺ = I, W B = 0, BᵀB = I; the grasp action applies the same W and W⁺."""
    kind, sc = case
    s = grid(11)
    _, ps, _ = _sample(kind, sc, s)
    gm = kind.grasp_map(sc, ps)
    n, w = len(sc.robots), kind.w
    assert gm.W.shape == (s.size, w, w * n)
    eye = np.broadcast_to(np.eye(w), (s.size, w, w))
    np.testing.assert_allclose(gm.W @ gm.Wpinv, eye, rtol=0, atol=1e-12)
    np.testing.assert_allclose(gm.W @ gm.B, 0.0, rtol=0, atol=1e-12)
    k = w * (n - 1)
    np.testing.assert_allclose(
        np.swapaxes(gm.B, 1, 2) @ gm.B,
        np.broadcast_to(np.eye(k), (s.size, k, k)),
        rtol=0,
        atol=1e-12,
    )
    act = kind.grasp_action(sc, ps)
    np.testing.assert_allclose(act.W, gm.W, rtol=0, atol=1e-12)
    np.testing.assert_allclose(act.Wpinv, gm.Wpinv, rtol=0, atol=1e-12)


def test_panel_wrench_at_rest_is_the_weight(case) -> None:
    """At rest (s̈ = ṡ = 0) the robots carry the panel's weight: F₀ = C₀ has the force
    m·g against gravity and no other force."""
    kind, sc = case
    _, ps, _ = _sample(kind, sc, grid(5))
    fw = kind.panel_wrench(sc, ps)
    names = WRENCH_COMPONENTS[kind.w]
    up = names.index("fz") if "fz" in names else names.index("fy")
    forces = [i for i, c in enumerate(names) if c.startswith("f")]
    np.testing.assert_allclose(fw.C0[:, up], sc.mass * sc.gravity, rtol=1e-12)
    others = [i for i in forces if i != up]
    np.testing.assert_allclose(fw.C0[:, others], 0.0, rtol=0, atol=1e-9)


def test_fuzzy_columns_are_the_world_x_forces(case) -> None:
    """The paper's ζ1 and ζ7 are f1x and f2x whatever the wrench layout."""
    kind, _ = case
    names = WRENCH_COMPONENTS[kind.w]
    c1, c7 = kind.fuzzy_columns((1, 7))
    assert (c1 // kind.w, names[c1 % kind.w]) == (0, "fx")
    assert (c7 // kind.w, names[c7 % kind.w]) == (1, "fx")


def test_altitude_is_the_grasp_point_height(case) -> None:
    """``altitude`` changes along the path as the grasp point's height does: the panel
    path's own height plus the rotated grasp offset; checked here by its derivative
    against the joint path's tool velocity (J q′), an independent route."""
    kind, sc = case
    s = np.linspace(0.1, 0.9, 5)
    h = 1e-6
    _, _, jp = _sample(kind, sc, s + h)
    _, _, jm = _sample(kind, sc, s - h)
    _, _, j0 = _sample(kind, sc, s)
    names = WRENCH_COMPONENTS[kind.w]
    # the tool's linear velocity rows are the first ones (vx, vy[, vz]); "up" is the
    # component named like the force against gravity
    up = names.index("fz") if "fz" in names else names.index("fy")
    for a, b, c in zip(jp, jm, j0, strict=True):
        d_alt = (kind.altitude(a) - kind.altitude(b)) / (2 * h)
        v = np.einsum("nij,nj->ni", c.J, c.dq)
        np.testing.assert_allclose(d_alt, v[:, up], rtol=1e-5, atol=1e-7)


def test_grasp_lever_and_separation_are_distances(case) -> None:
    kind, sc = case
    assert kind.grasp_lever(sc) > 0
    assert kind.grasp_separation(sc) > 0


def test_scene3d_holds_the_panel_and_shows_up_as_up(case) -> None:
    """The 3-D view's scene: a tool marker per robot on its grasp marker on the panel
    (the joint path holds the panel, an independent route to the same points), one pose
    per frame or one for a fixed part, rigid poses, and the altitude (the axis of the
    force against gravity) shown up."""
    kind, sc = case
    s = np.linspace(0.0, 1.0, 7)
    _, _, joints = _sample(kind, sc, s)
    scene = kind.scene3d(sc, s, [j.q for j in joints], ["#1f77b4"] * len(sc.robots))
    parts = {p.name: p for p in scene.parts}
    assert len(parts) == len(scene.parts) and "panel/box" in parts
    for r in sc.robots:
        tool, grasp = parts[f"{r.name}/tool"].poses, parts[f"panel/grasp_{r.name}"].poses
        np.testing.assert_allclose(tool[:, :3, 3], grasp[:, :3, 3], rtol=0, atol=1e-6)
    for p in scene.parts:
        assert p.poses.shape[0] in (1, s.size), p.name
        R = p.poses[:, :3, :3]
        np.testing.assert_allclose(
            np.einsum("nji,njk->nik", R, R), np.broadcast_to(np.eye(3), R.shape), rtol=0, atol=1e-9
        )
        assert p.mesh < len(scene.meshes)
    names = WRENCH_COMPONENTS[kind.w]
    up = names.index("fz") if "fz" in names else names.index("fy")
    np.testing.assert_allclose(
        scene.display[:3, :3] @ np.eye(3)[up], [0.0, 0.0, 1.0], rtol=0, atol=1e-12
    )


def test_collision_world_bounds_sweeps_and_obstacle_poses(case) -> None:
    """``collision_world``: unique body names, one ``robot.link`` per body of a robot,
    the panel; every bound at most the distance; two points' distances differ by at
    most the two bodies' sweeps between them, and at most the kind's pair steps (a
    sweep that undercounts a motion would let the search skip a near pair); an
    obstacle's pose back through its TOML value."""
    kind, sc = case
    world = kind.collision_world(sc)
    names = [b.name for b in world.bodies]
    assert len(set(names)) == len(names) and "panel" in names
    for b in world.bodies:
        if b.robot is not None:
            assert b.name == f"{sc.robots[b.robot].name}.{b.link}"
    s = np.linspace(0.0, 1.0, 41)
    _, _, joints = _sample(kind, sc, s)
    placed = world.place(s, joints)
    B = len(world.bodies)
    a, b = np.triu_indices(B, 1)
    m = np.repeat(np.arange(40), a.size)
    aa, bb = np.tile(a, 40), np.tile(b, 40)
    d0, d1 = placed.distance(m, aa, bb), placed.distance(m + 1, aa, bb)
    assert np.all(placed.bounds(m, aa, bb) <= d0 + 1e-9)
    move = placed.sweep(np.arange(40), np.arange(1, 41))  # (40, B)
    reach = move[m, aa] + move[m, bb]
    assert np.all(np.abs(d1 - d0) <= reach + 1e-9)
    assert np.any(reach > 1e-3)  # the bodies do move
    steps = placed.pair_steps(a, b).ravel()  # (40, P), point-major like m
    assert steps.shape == d0.shape and np.all(np.abs(d1 - d0) <= steps + 1e-9)
    ob = kind.obstacle_pose(kind.obstacle_pose_value(_obstacle(kind)), "pose")
    assert ob == (_obstacle(kind).xyz, _obstacle(kind).rpy)
    assert tomllib.loads(f"pose = {kind.pose_to_toml(_obstacle(kind))}")["pose"] == (
        kind.obstacle_pose_value(_obstacle(kind))
    )


def _obstacle(kind):
    from colift.core.shapes import Obstacle

    rpy = (0.0, 0.0, 0.4) if kind.obstacle_axes == 2 else (0.1, -0.2, 0.4)
    z = 0.0 if kind.obstacle_axes == 2 else 0.3
    return Obstacle("post", "sphere", radius=0.1, xyz=(0.5, -0.25, z), rpy=rpy)


def test_replay_carries_the_collision_world_as_detection_geoms(case) -> None:
    """``replay(..., contacts=True)``: one geom per collision-world body, named after
    it, that takes no part in the physics (no contact type or affinity, no mass) and
    leaves every body's mass and inertia as they are; MuJoCo's distance of each checked
    pair at the start equals the world's (1e-5 m: two distance algorithms, one shape)."""
    from colift.output.contacts import distances
    from colift.output.simulate import SimSettings
    from colift.planning.clearance import pairs_of

    kind, sc = case
    s = np.zeros(1)
    _, _, joints = _sample(kind, sc, s)
    q0 = [np.asarray(jp.q)[0] for jp in joints]
    plain = kind.replay(sc, q0, SimSettings())
    rp = kind.replay(sc, q0, SimSettings(), contacts=True)
    world = kind.collision_world(sc)
    g = rp.contact_geoms
    assert plain.contact_geoms.size == 0 and g.size == len(world.bodies)
    assert [rp.model.geom(int(k)).name for k in g] == [f"contact/{b.name}" for b in world.bodies]
    assert not rp.model.geom_contype[g].any() and not rp.model.geom_conaffinity[g].any()
    np.testing.assert_array_equal(rp.model.body_mass, plain.model.body_mass)
    np.testing.assert_array_equal(rp.model.body_inertia, plain.model.body_inertia)
    pairs = pairs_of(sc, world.bodies)
    got = distances(rp.model, g, pairs, rp.data.geom_xpos[g][None], rp.data.geom_xmat[g][None])
    want = world.place(s, joints).distance(np.zeros(pairs.a.size, int), pairs.a, pairs.b)
    np.testing.assert_allclose(got[0], want, atol=1e-5, rtol=0)
