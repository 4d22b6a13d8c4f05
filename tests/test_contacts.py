"""MuJoCo's contact report along a replay (issue 21): the replay's scene carries the
clearance check's geometry as detection-only geoms, and ``mj_geomDistance`` measures
the check's pairs at the recorded steps.

Oracles: the clearance check's own distance functions (the planar closed form; coal
on the convex hulls of the URDF meshes, placed by Pinocchio) at the replay's recorded
joint angles, computed here pair by pair; the replay without the geoms (the motion
must be the same to the bit); a cell built to collide at a known ``s``.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from conftest import paper_dict
from test_clearance import PIPE, S_HIT, _colliding

from colift import load_scenario, plan, scenario_from_dict
from colift.cli import main
from colift.core.shapes import Obstacle
from colift.errors import ColiftError
from colift.output.simulate import SimSettings, simulate
from colift.planning.clearance import CLASSES, pairs_of
from colift.problem.problem import build_problem
from colift.results.document import result_to_dict

#: MuJoCo's convex-convex distance (its own GJK, ``opt.ccd_tolerance`` 1e-6) against
#: coal's on the same hull vertices [m]: measured up to 1.1e-6 at the first pose of the
#: embedded ur5-pair, panda-pair and ur10-trio
SPATIAL_TOL = 1e-5
#: the planar panel without a size is a segment, MuJoCo's capsule of 1 nm radius
PLANAR_TOL = 1e-8


def _replays(sc):
    doc = result_to_dict(plan(sc, "none"))
    assert doc["status"] == "ok"
    return doc, simulate(doc), simulate(doc, SimSettings(contacts=False))


#: a turned bench clear of the paper cell's arms and panel, and a floor below it
BENCH = {"name": "bench", "shape": "box", "size": [0.6, 0.3], "pose": [1.2, 0.5, 0.2]}


@pytest.fixture(scope="module")
def paper_runs():
    """The paper cell with a bench, a floor and a panel of 1 m by 5 cm (a box)."""
    d = paper_dict()
    d["grid"] = {"points": 101}
    d["object"]["size"] = [1.0, 0.05]
    d.update(obstacles=[BENCH], cell={"floor": -0.05})
    sc = scenario_from_dict(d)
    return sc, *_replays(sc)


@pytest.mark.parametrize("runs", ["paper_runs", "ur5_runs"])
def test_every_pair_measures_the_same_in_mujoco_as_in_the_check(runs, request):
    """At the replay's first pose (the plan's ``q(0)``, the panel on the path's start),
    every checked pair's distance, MuJoCo's on the replay's geoms against the check's
    (closed form; coal): a geom on the wrong body, turned or sized wrong, or the
    floor facing the wrong way, is off."""
    from colift.output.contacts import distances

    sc, doc, _, _ = request.getfixturevalue(runs)
    q0 = [np.asarray(doc["q"][r.name])[0] for r in sc.robots]
    rp = sc.kind.replay(sc, q0, SimSettings(), contacts=True)
    world = sc.kind.collision_world(sc)
    pairs = pairs_of(sc, world.bodies)
    g = rp.contact_geoms
    got = distances(rp.model, g, pairs, rp.data.geom_xpos[g][None], rp.data.geom_xmat[g][None])[0]
    joints = tuple(type("Q", (), {"q": q[None]})() for q in q0)
    want = world.place(np.zeros(1), joints).distance(np.zeros(pairs.a.size, int), pairs.a, pairs.b)
    tol = PLANAR_TOL if len(q0[0]) == 3 else SPATIAL_TOL
    names = {n for p in range(pairs.a.size) for n in pairs.name(p)}
    assert {"floor", "panel"} <= names and len({"bench", "table"} & names) == 1
    np.testing.assert_allclose(got, want, atol=tol, rtol=0)


@pytest.fixture(scope="module")
def ur5_runs():
    sc = load_scenario("ur5-pair").with_grid(21)
    sc = dataclasses.replace(sc, obstacles=sc.obstacles + (PIPE,))
    return sc, *_replays(sc)


@pytest.mark.parametrize("runs", ["paper_runs", "ur5_runs"])
def test_the_detection_geoms_change_nothing_in_the_replay(runs, request):
    """With and without the contact geoms: the same motion, forces and verdict rows
    to the bit (a geom that weighed something, or collided, would move them)."""
    _, _, with_, without = request.getfixturevalue(runs)
    assert with_.contacts is not None and without.contacts is None
    assert set(with_.series) == set(without.series)
    for key, v in without.series.items():
        np.testing.assert_array_equal(with_.series[key], v, err_msg=key)
    assert with_.final_state == without.final_state
    assert {k: v for k, v in with_.checks.items() if k != "contacts"} == without.checks
    assert "contacts" in with_.checks and "contacts" not in without.checks


def _at_recorded_steps(sc, sim):
    """The clearance check's distance of every pair at the replay's recorded joint
    angles (its ``s`` the path's at each step's time): (R, P) and the pairs."""
    world = sc.kind.collision_world(sc)
    pairs = pairs_of(sc, world.bodies)
    q = sim.series["q"]  # (R, n, nj)
    s = sim.series["s_ref"]
    joints = tuple(type("Q", (), {"q": q[:, i]})() for i in range(q.shape[1]))
    placed = world.place(s, joints)
    R, P = s.size, pairs.a.size
    m = np.repeat(np.arange(R), P)
    return placed.distance(m, np.tile(pairs.a, R), np.tile(pairs.b, R)).reshape(R, P), pairs


def _panel_reach(sc) -> float:
    """How far any point of the panel's body lies from its frame's origin, at most [m]."""
    world = sc.kind.collision_world(sc)
    k = [b.name for b in world.bodies].index("panel")
    part = world.part(k)
    if len(part) == 5 and isinstance(part[2], np.ndarray):  # planar: its vertices
        return float(np.linalg.norm(part[2][: part[3]], axis=1).max())
    T, half = part[4], np.asarray(part[3].halfSide)  # spatial: its box on the COM
    return float(np.linalg.norm(T[:3, 3]) + np.linalg.norm(half))


@pytest.mark.parametrize(("runs", "tol"), [("paper_runs", PLANAR_TOL), ("ur5_runs", SPATIAL_TOL)])
def test_mujoco_distances_equal_the_clearance_checks_at_the_same_instants(runs, tol, request):
    """Each class's smallest distance over the replay, MuJoCo's against the clearance
    check's distance functions at the same recorded joint angles: equal to ``tol``
    (the same shapes; two distance algorithms). Pairs with the panel also differ by
    how far the replay's panel strays from the path's pose there (the check places
    the panel on the path): its position error plus its angle error times the panel's
    reach from its frame's origin."""
    sc, _, sim, _ = request.getfixturevalue(runs)
    D, pairs = _at_recorded_steps(sc, sim)
    c = sim.contacts
    assert c.steps == D.shape[0] and c.pairs == D.shape[1]
    stray = np.max(
        sim.series["position_error_mm"] * 1e-3
        + np.radians(sim.series["angle_error_deg"]) * _panel_reach(sc)
    )
    assert 0 < stray < 5e-3
    for k, name in enumerate(CLASSES):
        cols = pairs.cls == k
        if not cols.any():
            assert name not in c.per_class
            continue
        want = D[:, cols].min()
        slack = tol + (stray if "panel" in name else 0.0)
        assert c.per_class[name]["min"] == pytest.approx(want, abs=slack), name
        assert c.per_class[name]["steps_in_contact"] == 0
    assert c.min == min(e["min"] for e in c.per_class.values()) > 0
    assert c.touching == () and c.steps_in_contact == 0 and c.judged
    assert 0 < c.exact < c.pairs * c.steps  # the bounding spheres cleared some
    assert sim.checks["contacts"] == {"value": 0, "limit": 0, "ok": True, "steps": 0, "pairs": []}


def test_the_pipe_is_measured_on_its_own_shape(ur5_runs):
    """The extra obstacle (a turned cylinder) is among MuJoCo's pairs: its nearest
    link's distance, at MuJoCo's instant, is the check's there."""
    sc, _, sim, _ = ur5_runs
    D, pairs = _at_recorded_steps(sc, sim)
    cols = [p for p in range(pairs.a.size) if "pipe" in pairs.name(p)]
    assert len(cols) > 10
    near = D[:, cols].min()
    assert 0.02 < near < 0.2  # a pair that matters, not one of the floor's
    # the class holds the pipe's pairs: its minimum is at most the pipe's nearest
    assert sim.contacts.per_class["arm-obstacle"]["min"] <= near + SPATIAL_TOL


def _collision_and_replay(sc):
    """The clearance check's collision, and the replay of the same plan made without
    the check (a plan that collides is not simulated; this one is the same motion)."""
    hit = plan(sc)
    assert hit.status == "collision"
    doc = result_to_dict(plan(sc.with_planner(collision_check=False)))
    assert doc["status"] == "ok" and doc["traversal_time"] == hit.traversal_time
    return hit.clearance, simulate(doc)


def test_a_planar_arm_sweeping_through_a_disc_touches_it_in_mujoco():
    """The disc on the left arm's second link at s = 0.5: MuJoCo finds that pair in
    contact, deepest within one grid step of where the check found it, the disc's
    centre on the link (distance minus both radii, as the check measures it); the
    plan does not check its clearance, so the contacts are reported, not judged."""
    sc = _colliding()
    clr, sim = _collision_and_replay(sc)
    c = sim.contacts
    e = c.per_class["arm-obstacle"]
    step = 1.0 / (sc.grid_points - 1)
    assert e["pair"] == ["left.link2", "post"] == list(clr.pair)
    assert abs(e["s"] - clr.s) <= step and abs(e["s"] - S_HIT) <= step
    assert e["min"] == pytest.approx(clr.min, abs=2e-3) and e["min"] < -0.01
    assert e["steps_in_contact"] > 0 and ("left.link2", "post") in c.touching
    # the steps in contact: the check's own distance at the recorded angles (a sphere
    # and a capsule overlap by the same depth in both)
    D, pairs = _at_recorded_steps(sc, sim)
    cols = pairs.cls == CLASSES.index("arm-obstacle")
    assert e["steps_in_contact"] == int(np.any(D[:, cols] < 0, axis=1).sum())
    row = sim.checks["contacts"]
    assert row["value"] == len(c.touching) >= 1 and row["limit"] is None and row["ok"]
    assert not c.judged and sim.passed
    # the instant: MuJoCo's deepest step lies within one grid step's time of the check's
    ts = np.asarray(sim.series["t"])
    s_ref = np.asarray(sim.series["s_ref"])
    near = ts[np.abs(s_ref - clr.s) <= step]
    assert near.min() <= e["t"] <= near.max() and near.min() <= clr.t <= near.max()
    # judged (a plan whose scenario checks its clearance), the same contacts fail
    judged = dataclasses.replace(c, judged=True).row()
    assert judged["limit"] == 0 and not judged["ok"] and judged["value"] == row["value"]


def test_a_spatial_arm_through_a_ball_touches_it_in_mujoco():
    """``ur5-pair`` (a coarse grid) with a ball on the right forearm's box centre at
    s = 0.5 (from the check's own placement there): MuJoCo finds that pair in
    contact within one grid step of the check's ``s``."""
    sc = load_scenario("ur5-pair").with_grid(21)
    pb = build_problem(sc, np.array([0.0, 0.5]))
    world = sc.kind.collision_world(sc)
    k = [b.name for b in world.bodies].index("right.forearm_link")
    centre = world.place(pb.s, pb.joints).centre[1, k]
    ball = Obstacle("ball", "sphere", radius=0.03, xyz=tuple(float(v) for v in centre))
    sc = dataclasses.replace(sc, obstacles=sc.obstacles + (ball,))
    clr, sim = _collision_and_replay(sc)
    e = sim.contacts.per_class["arm-obstacle"]
    assert clr.pair == ("right.forearm_link", "ball") and tuple(e["pair"]) == clr.pair
    step = 1.0 / (sc.grid_points - 1)
    assert abs(e["s"] - clr.s) <= step and abs(clr.s - 0.5) <= step
    assert e["min"] < -0.03 and clr.min < -0.03
    assert ("right.forearm_link", "ball") in sim.contacts.touching


def test_cli_writes_the_contacts_and_no_contacts_turns_them_off(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "paper", "--grid", "51", "-o", str(out)]) == 0
    sim_out = tmp_path / "sim.json"
    assert main(["simulate", str(out), "-o", str(sim_out)]) == 0
    text = capsys.readouterr().out
    assert "contacts" in text and "MuJoCo's smallest distance" in text
    doc = json.loads(sim_out.read_text())
    for cls, e in doc["contacts"]["per_class"].items():  # one line per class, as measured
        line = next(ln for ln in text.splitlines() if ln.strip().startswith(cls + " "))
        assert f"{e['min']:.4f} m" in line and f"t={e['t']:.4f} s" in line
        assert f"{e['steps_in_contact']} steps in contact" in line
    doc = json.loads(sim_out.read_text())
    assert doc["settings"]["contacts"] is True
    assert set(doc["contacts"]["per_class"]) == {"arm-arm", "arm-self", "arm-panel"}
    assert doc["checks"]["contacts"]["limit"] == 0
    assert np.asarray(doc["series"]["q"]).shape == (len(doc["series"]["t"]), 2, 3)
    assert main(["simulate", str(out), "--no-contacts", "-o", str(sim_out)]) == 0
    assert "MuJoCo's smallest distance" not in capsys.readouterr().out
    doc = json.loads(sim_out.read_text())
    assert doc["contacts"] is None and "contacts" not in doc["checks"]


def test_bad_contacts_setting_is_named():
    with pytest.raises(ColiftError, match=r"simulate.contacts: must be true or false, got 'yes'"):
        SimSettings(contacts="yes")


def test_a_cell_without_readable_collision_meshes_still_replays(tmp_path):
    """A URDF whose collision mesh is missing: the clearance check is turned off in
    the scenario (its error says to), and the replay runs as before, without contacts
    (the plan would not have been made with the check on)."""
    import tomllib

    from colift.robots.spatial.robot import model_path
    from colift.scenario import scenario_to_toml

    bad = tmp_path / "ur5.urdf"
    bad.write_text(
        model_path("ur5").read_text().replace("meshes/ur5/collision/forearm.stl", "gone.stl")
    )
    d = tomllib.loads(scenario_to_toml(load_scenario("ur5-pair")))
    for r in d["robots"]:
        r.pop("model")
        r["urdf"] = str(bad)
    sc = scenario_from_dict(d).with_grid(11).with_planner(collision_check=False)
    sim = simulate(result_to_dict(plan(sc, "none")))
    assert sim.contacts is None and "contacts" not in sim.checks
    assert sim.checks["panel_position_error_mm"]["ok"]


def _captured(doc, monkeypatch):
    """The arguments ``simulate`` hands :func:`measure_contacts` (the recorded poses)."""
    import colift.output.simulate as sim_mod

    seen = []
    real = sim_mod.measure_contacts

    def spy(*args):
        seen.append(args)
        return real(*args)

    monkeypatch.setattr(sim_mod, "measure_contacts", spy)
    simulate(doc)
    return seen[0]


def test_the_bounds_leave_out_no_nearer_pair(ur5_runs, monkeypatch):
    """The report computes only what its bounds cannot clear. With bounds that are
    valid but mislead (every distance less 0.3 m, each class's nearest less nothing,
    so it comes last; then exact where pairs touch and each class's nearest less 1 m,
    so a class's search stops at its deepest contact and leaves the shallower ones to
    the pass over every bound below 0), each class's minimum, its pair and instant,
    the pairs and steps in contact equal brute force over every pair at every step
    (``distances``): a search that stops after its first batch, or a pass that leaves
    out a pair that may touch, misses them. On ``ur5-pair`` and on the planar cell
    built to collide."""
    import colift.output.contacts as C

    planar = result_to_dict(plan(_colliding().with_planner(collision_check=False)))
    for args in [_captured(doc, monkeypatch) for doc in (ur5_runs[1], planar)]:
        model, geoms, pairs, xpos, xmat = args[:5]
        full = C.distances(model, geoms, pairs, xpos, xmat)
        last, first = full - 0.3, np.where(full < 0, full, full - 0.3)
        for c in range(len(CLASSES)):
            cols = np.flatnonzero(pairs.cls == c)
            if cols.size:
                r, k = np.unravel_index(np.argmin(full[:, cols]), (full.shape[0], cols.size))
                last[r, cols[k]] = full[r, cols[k]]
                first[r, cols[k]] = full[r, cols[k]] - 1.0
        for bounds in (last, first):
            monkeypatch.setattr(C, "lower_bounds", lambda *a, b=bounds: b)
            _same_as_brute_force(C.measure_contacts(*args), full, pairs, args[5])
    assert (full < 0).sum() > 10  # the planar cell: the search had contacts to find


def _same_as_brute_force(got, full, pairs, t):
    """The report ``got`` against every distance ``full`` (R, P) at the steps ``t``."""
    for c, name in enumerate(CLASSES):
        cols = np.flatnonzero(pairs.cls == c)
        if not cols.size:
            continue
        e = got.per_class[name]
        assert e["min"] == full[:, cols].min()
        # the pair and instant it names have that distance (several may tie)
        r = int(np.flatnonzero(t == e["t"])[0])
        p = next(p for p in cols if list(pairs.name(p)) == e["pair"])
        assert full[r, p] == e["min"]
        assert e["steps_in_contact"] == int(np.any(full[:, cols] < 0, axis=1).sum())
    hit = np.flatnonzero(np.any(full < 0, axis=0))
    assert got.touching == tuple(pairs.name(p) for p in hit)
    assert got.steps_in_contact == int(np.any(full < 0, axis=1).sum())


def test_chunks_of_steps_report_what_all_steps_at_once_do(monkeypatch):
    """The recorded steps measured 7 at a time (``CHUNK`` made that small) on the
    planar cell built to collide: the same report as all steps at once but for how
    many distances were computed, and brute force's; a chunk's step offset lost
    misplaces ``t``, pairs in contact in one chunk only are forgotten by the next."""
    import colift.output.contacts as C

    planar = result_to_dict(plan(_colliding().with_planner(collision_check=False)))
    args = _captured(planar, monkeypatch)
    whole = C.measure_contacts(*args)
    monkeypatch.setattr(C, "CHUNK", 7 * args[2].a.size)
    chunked = C.measure_contacts(*args)
    assert dataclasses.replace(chunked, exact=whole.exact) == whole
    full = C.distances(*args[:5])
    _same_as_brute_force(chunked, full, args[2], args[5])
    assert args[5].size > 7 * 10 and chunked.steps_in_contact > 10
