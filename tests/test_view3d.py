"""The interactive 3-D view (issue 23 item 9): scene, page, Chromium, CLI; the GIF's
floor, shadows, grasp markers and default slow-down.

Oracles: Pinocchio's forward kinematics of the URDF loaded here, apart from colift
(its full model, its own visual geometry); the planar arms' kinematics by hand
(``base + Σ l_k (cos φ_k, sin φ_k)``, ``φ_k = q_1 + … + q_k``); the panel's grasp points,
which the arms must hold; the GIF's own frame durations.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil

import numpy as np
import pytest

from colift import plan
from colift.cli import main
from colift.core.shapes import Obstacle
from colift.errors import ColiftError
from colift.output.view3d import MIN_MOTION, view_frames, view_html
from colift.results.document import result_to_dict, scenario_of
from colift.scenario import load_scenario

ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--no-first-run"]


@pytest.fixture(scope="module")
def docs():
    return {
        "paper": result_to_dict(plan(load_scenario("paper").with_grid(31), "none")),
        "ur5-pair": result_to_dict(plan(load_scenario("ur5-pair").with_grid(31), "none")),
    }


#: an obstacle given to the view besides the scenario's (its pose: Rz(0.3) by rpy)
WALL = Obstacle("wall", "box", size=(0.1, 0.8, 0.5), xyz=(0.9, 0.0, 0.25), rpy=(0.0, 0.0, 0.3))


@pytest.fixture(scope="module")
def pages(docs, tmp_path_factory):
    """The plans' pages: ``ur5-pair`` written by ``colift animate --out view.html`` (the
    scenario's table and floor), then again with :data:`WALL` added; ``paper`` alone."""
    d = tmp_path_factory.mktemp("view")
    out = {"paper": d / "paper.html", "ur5-pair": d / "ur5-pair.html", "wall": d / "wall.html"}
    out["paper"].write_text(view_html(docs["paper"]))
    (d / "r.json").write_text(json.dumps(docs["ur5-pair"]))
    assert main(["animate", str(d / "r.json"), "--out", str(out["ur5-pair"])]) == 0
    sc = scenario_of(docs["ur5-pair"])
    out["wall"].write_text(view_html(docs["ur5-pair"], (*sc.obstacles, WALL), sc.floor))
    return out


def _pose(axis, p, angle=0.3):
    import pinocchio as pin

    T = np.eye(4)
    T[:3, :3] = pin.exp3(np.asarray(axis, dtype=float) * angle)
    T[:3, 3] = p
    return T


def _hand_fk(robot, q):
    """Base, joints and tool of a 3R arm (k, 2) at joints ``q`` (3,), by hand."""
    phi = np.cumsum(q)
    pts = [np.asarray(robot.base, dtype=float)]
    for L, a in zip(robot.link_lengths, phi, strict=True):
        pts.append(pts[-1] + L * np.array([np.cos(a), np.sin(a)]))
    return np.array(pts)


def _joints_at(doc, name, t):
    qi = np.asarray(doc["q"][name], dtype=float)
    return np.array([np.interp(t, doc["t"], qi[:, j]) for j in range(qi.shape[1])])


class _UR5:
    """Pinocchio's own model of example-robot-data's UR5 and its visual geometry."""

    def __init__(self):
        import pinocchio as pin

        from colift.robots.spatial.robot import model_path, robots_share_dir

        path = str(model_path("ur5"))
        self.model = pin.buildModelFromUrdf(path)
        share = str(robots_share_dir().parents[1])
        self.geom = pin.buildGeomFromUrdf(self.model, path, pin.VISUAL, package_dirs=[share])
        self.data, self.gdata = self.model.createData(), self.geom.createData()

    def placements(self, robot, q):
        """World poses of the geometry ``wrist_3_link_0`` and the frame ``tool0``."""
        import pinocchio as pin

        base = np.eye(4)
        base[:3, :3] = pin.rpy.rpyToMatrix(*robot.base_rpy)
        base[:3, 3] = robot.base_xyz
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata)
        pin.updateFramePlacements(self.model, self.data)
        g = self.geom.getGeometryId("wrist_3_link_0")
        f = self.model.getFrameId("tool0")
        return base @ self.gdata.oMg[g].homogeneous, base @ self.data.oMf[f].homogeneous


# ------------------------------------------------------------------ the scene (no browser)


def test_planar_scene_follows_the_arms_and_holds_the_panel(docs):
    """Catches: a link placed from the wrong joints, the tool marker at an elbow, the
    panel's grasp markers off the grasp points, the frames not interpolated in t."""
    doc = docs["paper"]
    sc = scenario_of(doc)
    t, s, q = view_frames(doc)
    assert t[0] == 0 and t[-1] == pytest.approx(doc["traversal_time"], rel=1e-12)
    assert np.all(np.diff(t) > 0) and t.size >= 121
    scene = sc.kind.scene3d(sc, s, q, ["#1f77b4", "#d62728"])
    parts = {p.name: p for p in scene.parts}
    for r in sc.robots:
        k = t.size // 3
        pts = _hand_fk(r, _joints_at(doc, r.name, t[k]))
        np.testing.assert_allclose(
            parts[f"{r.name}/tool"].poses[k, :2, 3], pts[-1], rtol=0, atol=1e-9
        )
        np.testing.assert_allclose(
            parts[f"{r.name}/link2"].poses[k, :2, 3], 0.5 * (pts[1] + pts[2]), rtol=0, atol=1e-9
        )
        # the arms hold the panel: exactly at the plan's grid points, closely between
        tool, grasp = parts[f"{r.name}/tool"].poses, parts[f"panel/grasp_{r.name}"].poses
        for k in (0, t.size - 1):
            np.testing.assert_allclose(tool[k, :3, 3], grasp[k, :3, 3], rtol=0, atol=1e-6)
        assert np.abs(tool[:, :3, 3] - grasp[:, :3, 3]).max() < 5e-3
        assert np.all(tool[:, 2, 3] == 0)  # in the plane z = 0
    # the display turns the arms' altitude y up
    np.testing.assert_allclose(scene.display[:3, :3] @ [0, 1, 0], [0, 0, 1], rtol=0, atol=1e-15)


def test_spatial_scene_against_pinocchio(docs):
    """Catches: the base pose left out or applied twice, a locked/free joint mapped to
    the wrong coordinate, the tool marker on another frame, grasp markers not on the
    panel's grasp points."""
    doc = docs["ur5-pair"]
    sc = scenario_of(doc)
    t, s, q = view_frames(doc)
    scene = sc.kind.scene3d(sc, s, q, ["#1f77b4", "#d62728"])
    parts = {p.name: p for p in scene.parts}
    ur5 = _UR5()
    for r in sc.robots:
        for k in (0, t.size // 2, t.size - 1):
            wrist, tool = ur5.placements(r, _joints_at(doc, r.name, t[k]))
            np.testing.assert_allclose(
                parts[f"{r.name}/wrist_3_link_0"].poses[k], wrist, rtol=0, atol=1e-9
            )
            np.testing.assert_allclose(parts[f"{r.name}/tool"].poses[k], tool, rtol=0, atol=1e-9)
        tool, grasp = parts[f"{r.name}/tool"].poses, parts[f"panel/grasp_{r.name}"].poses
        for k in (0, t.size - 1):
            np.testing.assert_allclose(tool[k, :3, 3], grasp[k, :3, 3], rtol=0, atol=1e-5)
    assert len(scene.meshes) == 7  # the two arms share the UR5 meshes
    meshes = [p for p in scene.parts if p.shape == "mesh"]
    assert len(meshes) == 14 and all(scene.meshes[p.mesh].triangles.shape[0] > 100 for p in meshes)


def test_decimation_keeps_the_shape():
    """Catches: clustering that moves vertices beyond one cell, keeps collapsed
    triangles, or indexes the wrong vertices (a sphere's vertices must stay near it)."""
    from colift.robots.scene3d import decimate

    u, v = np.meshgrid(np.linspace(0, np.pi, 60), np.linspace(0, 2 * np.pi, 120), indexing="ij")
    P = np.stack([np.sin(u) * np.cos(v), np.sin(u) * np.sin(v), np.cos(u)], -1).reshape(-1, 3)
    idx = np.arange(60 * 120).reshape(60, 120)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tri = np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]).reshape(-1, 3)
    m = decimate(P, tri, 0.1)
    r = np.linalg.norm(m.vertices, axis=1)
    assert np.all(np.abs(r - 1) < 0.1)
    assert 1000 < m.triangles.shape[0] < tri.shape[0] / 4
    t = m.triangles
    assert np.all((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2]))


def test_obstacles_are_checked(docs):
    """Catches: something other than a scenario's obstacle drawn as one."""
    with pytest.raises(ColiftError, match=r"obstacles\[1\]: must be an Obstacle, got dict"):
        view_html(docs["ur5-pair"], (WALL, {"shape": "box"}))  # type: ignore[arg-type]


def _payload(path):
    text = path.read_text()
    m = re.search(r"<script type='application/json' id='colift-scene'>(.*?)</script>", text)
    return json.loads(m.group(1).replace("<\\/", "</"))


def test_the_scenarios_obstacles_and_floor_are_in_the_page(pages, docs):
    """Catches: the CLI's page without the scenario's table or floor, a box drawn at the
    wrong size, a floor whose top is not the scenario's floor height, an obstacle's
    rotation lost or transposed (the wall's ``rpy`` against Pinocchio's ``exp3``)."""
    import base64

    sc = scenario_of(docs["ur5-pair"])
    parts = {p["name"]: p for p in _payload(pages["ur5-pair"])["parts"]}
    (table,) = sc.obstacles
    got = parts["obstacles/table"]
    assert got["shape"] == "box" and got["size"] == pytest.approx(table.size)
    floor = parts["obstacles/floor"]
    T = np.frombuffer(base64.b64decode(floor["poses"]), np.float32).reshape(4, 4).T
    assert T[2, 3] + 0.5 * floor["size"][2] == pytest.approx(sc.floor, abs=1e-6)
    assert "obstacles/wall" not in parts
    wall = {p["name"]: p for p in _payload(pages["wall"])["parts"]}["obstacles/wall"]
    T = np.frombuffer(base64.b64decode(wall["poses"]), np.float32).reshape(4, 4).T
    np.testing.assert_allclose(T, _pose([0.0, 0.0, 1.0], [0.9, 0.0, 0.25]), rtol=0, atol=1e-6)
    assert not any(p["name"].startswith("obstacles/") for p in _payload(pages["paper"])["parts"])


def test_a_plane_cells_obstacles_are_drawn_in_its_plane(docs):
    """Catches: a rectangle or a disc of a cell in a plane drawn with no depth or off its
    pose, a floor drawn along the wrong axis (in a plane it is ``y = floor``)."""
    import base64

    from conftest import paper_dict

    from colift import scenario_from_dict

    d = paper_dict()
    d["grid"] = {"points": 31}
    d["obstacles"] = [
        {"name": "bench", "shape": "box", "size": [0.6, 0.3], "pose": [1.2, 0.5, 0.2]},
        {"name": "post", "shape": "sphere", "radius": 0.05, "pose": [0.6, 1.5, 0.0]},
    ]
    d["cell"] = {"floor": -0.05}
    sc = scenario_from_dict(d)
    doc = result_to_dict(plan(sc.with_planner(collision_check=False), "none"))
    page = view_html(doc, sc.obstacles, sc.floor)
    m = re.search(r"<script type='application/json' id='colift-scene'>(.*?)</script>", page)
    parts = {p["name"]: p for p in json.loads(m.group(1).replace("<\\/", "</"))["parts"]}

    def pose(name):
        raw = base64.b64decode(parts[name]["poses"])
        return np.frombuffer(raw, np.float32).reshape(4, 4).T

    c, s_ = np.cos(0.2), np.sin(0.2)  # the bench's pose [x, y, θ] by hand
    want = np.array([[c, -s_, 0, 1.2], [s_, c, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_allclose(pose("obstacles/bench"), want, rtol=0, atol=1e-6)
    assert parts["obstacles/bench"]["size"][:2] == pytest.approx([0.6, 0.3])
    assert parts["obstacles/bench"]["size"][2] > 0
    assert parts["obstacles/post"]["shape"] == "cylinder"  # a disc, along the plane's normal
    assert parts["obstacles/post"]["size"][0] == pytest.approx(0.05)
    np.testing.assert_allclose(pose("obstacles/post")[:3, 3], [0.6, 1.5, 0.0], rtol=0, atol=1e-6)
    top = pose("obstacles/floor")[1, 3] + 0.5 * parts["obstacles/floor"]["size"][1]
    assert top == pytest.approx(-0.05, abs=1e-6)


def test_page_is_self_contained(pages):
    """Catches: a script, stylesheet or image fetched from a URL instead of inlined."""
    for path in pages.values():
        text = path.read_text()
        assert re.findall(r"<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=", text) == []
        assert text.count("<script") == 3  # the scene's data, meshcat's viewer, ours
        assert path.stat().st_size < 10e6


# ------------------------------------------------------------------ in Chromium


def _browser(p):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if os.environ.get("COLIFT_REQUIRE_BROWSER"):
            pytest.fail("chromium is required (COLIFT_REQUIRE_BROWSER) but not installed")
        pytest.skip("chromium not installed")
    return p.chromium.launch(executable_path=exe, args=ARGS)


def _open(browser, path):
    """The page loaded with every network request refused and recorded; the errors."""
    page = browser.new_page(viewport={"width": 480, "height": 360})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))

    def refuse(route):
        errors.append(f"network: {route.request.url}")
        route.abort()

    page.route(re.compile(r"^(https?|wss?)://"), refuse)
    page.goto(path.as_uri())
    page.wait_for_function("() => window.colift !== undefined")
    page.wait_for_timeout(300)
    return page, errors


def _slide(page, k):
    page.eval_on_selector(
        "#colift-slider", "(e, k) => { e.value = k; e.dispatchEvent(new Event('input')); }", k
    )
    page.wait_for_timeout(150)


def _press(page):
    """The play/pause button pressed (its click handler, as a mouse click runs it)."""
    page.evaluate("() => document.getElementById('colift-play').click()")


def _canvas(page):
    from PIL import Image

    png = page.locator("#colift-pane canvas").screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


def test_spatial_view_in_chromium(pages, docs):
    """Catches: console errors, a blank canvas, a slider that does not move the arms,
    poses written row-major or in float16, the slider's frame not at its time, play
    that does not advance, pause that does not stop, the scenario's table missing from
    the page ``colift animate`` writes or drawn elsewhere."""
    from playwright.sync_api import sync_playwright

    doc = docs["ur5-pair"]
    sc = scenario_of(doc)
    ur5 = _UR5()
    with sync_playwright() as p:
        browser = _browser(p)
        try:
            page, errors = _open(browser, pages["ur5-pair"])
            F = page.evaluate("() => colift.frames")
            first = _canvas(page)
            assert len(np.unique(first.reshape(-1, 3), axis=0)) > 50  # something is drawn
            for k in (F // 3, F - 1):
                _slide(page, k)
                assert page.evaluate("() => document.getElementById('colift-slider').value") == str(
                    k
                )
                tk = page.evaluate(f"() => colift.t[{k}]")
                for r in sc.robots:
                    wrist, tool = ur5.placements(r, _joints_at(doc, r.name, tk))
                    got = np.array(page.evaluate(f"() => colift.matrix('{r.name}/wrist_3_link_0')"))
                    np.testing.assert_allclose(got.reshape(4, 4).T, wrist, rtol=0, atol=2e-6)
                    got = np.array(page.evaluate(f"() => colift.matrix('{r.name}/tool')"))
                    np.testing.assert_allclose(got.reshape(4, 4).T, tool, rtol=0, atol=2e-6)
            last = _canvas(page)
            moved = np.any(np.abs(first - last) > 30, axis=2).sum()
            assert moved > 2000, moved  # the arms and the panel drawn elsewhere
            (table,) = sc.obstacles  # the scenario's, as its TOML places it
            got = np.array(page.evaluate("() => colift.matrix('obstacles/table')")).reshape(4, 4).T
            want = np.eye(4)
            want[:3, 3] = [0.55, 0.0, 0.0485]  # ur5-pair.toml: pose = {xyz = [0.55, 0, 0.0485]}
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
            _slide(page, 0)
            _press(page)  # play
            assert page.evaluate("() => colift.playing()")
            _press(page)  # pause
            assert not page.evaluate("() => colift.playing()")
            k2 = page.evaluate("() => document.getElementById('colift-slider').value")
            page.wait_for_timeout(300)
            assert page.evaluate("() => document.getElementById('colift-slider').value") == k2
            # played from the start, the motion lasts at least 3 s and ends on the last frame
            _slide(page, 0)
            t0 = page.evaluate("() => performance.now()")
            _press(page)
            page.wait_for_function(
                "() => Number(document.getElementById('colift-slider').value) > 0"
            )  # it advances
            page.wait_for_function("() => !colift.playing()", timeout=30_000)
            t1 = page.evaluate("() => performance.now()")
            assert t1 - t0 >= 1000 * MIN_MOTION * 0.98
            assert page.evaluate("() => document.getElementById('colift-slider').value") == str(
                F - 1
            )
            assert errors == []
        finally:
            browser.close()


def test_planar_view_in_chromium(pages, docs):
    """Catches: the planar arms not drawn or not moved by the slider, the tool off the
    hand-derived kinematics, the default speed not slowing a short motion to 3 s."""
    from playwright.sync_api import sync_playwright

    doc = docs["paper"]
    sc = scenario_of(doc)
    with sync_playwright() as p:
        browser = _browser(p)
        try:
            page, errors = _open(browser, pages["paper"])
            F = page.evaluate("() => colift.frames")
            first = _canvas(page)
            _slide(page, F - 1)
            moved = np.any(np.abs(first - _canvas(page)) > 30, axis=2).sum()
            assert moved > 1000, moved
            for k in (F // 2, F - 1):
                _slide(page, k)
                tk = page.evaluate(f"() => colift.t[{k}]")
                for r in sc.robots:
                    tool = _hand_fk(r, _joints_at(doc, r.name, tk))[-1]
                    got = np.array(page.evaluate(f"() => colift.matrix('{r.name}/tool')"))
                    np.testing.assert_allclose(got[12:15], [*tool, 0.0], rtol=0, atol=2e-6)
            T = doc["traversal_time"]
            speed = float(page.evaluate("() => document.getElementById('colift-speed').value"))
            assert T < MIN_MOTION and T / speed == pytest.approx(MIN_MOTION)
            assert errors == []
        finally:
            browser.close()


# ------------------------------------------------------------------ CLI


def test_cli_animate_writes_the_view(tmp_path, docs, capsys):
    """Catches: the .html extension ignored (a GIF written), --slow accepted where it
    does nothing, a half-written file after a refusal."""
    src = tmp_path / "r.json"
    src.write_text(json.dumps(docs["paper"]))
    out = tmp_path / "v.html"
    assert main(["animate", str(src), "--out", str(out)]) == 0
    text = out.read_text()
    assert text.startswith("<!DOCTYPE html>") and "colift-slider" in text
    bad = tmp_path / "w.html"
    assert main(["animate", str(src), "--out", str(bad), "--slow", "2"]) == 2
    assert "--slow" in capsys.readouterr().err and not bad.exists()
    assert main(["animate", str(src), "--out", str(tmp_path / "v.png")]) == 2
    err = capsys.readouterr().err
    assert ".html" in err and "v.png" in err
    infeasible = dict(docs["paper"], status="infeasible")
    src.write_text(json.dumps(infeasible))
    assert main(["animate", str(src), "--out", str(tmp_path / "x.html")]) == 2
    assert "status" in capsys.readouterr().err and not (tmp_path / "x.html").exists()


# ------------------------------------------------------------------ the GIF


def _durations(gif: bytes) -> list[int]:
    from PIL import Image

    im = Image.open(io.BytesIO(gif))
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(im.info["duration"])
    return out


def test_gif_slows_a_short_motion_to_three_seconds(docs):
    """Catches: no default slow-down (a 0.7 s motion flashes by), a slow-down applied
    to a motion that already lasts 3 s, the hold counted as motion."""
    from colift.output.animate import animation_gif

    doc = docs["paper"]
    T = doc["traversal_time"]
    assert T < MIN_MOTION
    total = sum(_durations(animation_gif(doc, fps=2, hold=0.5))) / 1000
    # frames every 0.5 s of the GIF up to 3 s of motion and the 0.5 s hold
    assert total == pytest.approx(0.5 * len(np.arange(0.0, MIN_MOTION + 0.5 + 1e-12, 0.5)))
    assert total - 0.5 >= MIN_MOTION
    long = dict(doc, t=(np.asarray(doc["t"]) * 5 / T).tolist())  # the same motion in 5 s
    total = sum(_durations(animation_gif(long, fps=2, hold=0.5))) / 1000
    assert total == pytest.approx(0.5 * len(np.arange(0.0, 5.5 + 1e-12, 0.5)))


@pytest.mark.parametrize("name", ["paper", "ur5-pair"])
def test_gif_stage_draws_floor_shadows_and_grasp_markers(docs, name):
    """Catches: grasp markers drawn off the panel's grasp points, shadows not on the
    floor or not under the arms, no floor."""
    import matplotlib.pyplot as plt

    doc = docs[name]
    sc = scenario_of(doc)
    s = np.asarray(doc["s"])
    q = [np.asarray(doc["q"][r.name]) for r in sc.robots]
    stage = sc.kind.stage(sc, s, q, ["#1f77b4", "#d62728"])
    fig = plt.figure()
    try:
        stage.setup(fig, "t")
        k = len(s) // 2
        stage.pose(float(s[k]), [qi[k] for qi in q], "clock")
        for i, r in enumerate(sc.robots):
            ring = stage.grasps[i]
            if name == "paper":
                tool = _hand_fk(r, q[i][k])[-1]
                np.testing.assert_allclose(
                    [ring.get_xdata()[0], ring.get_ydata()[0]], tool, rtol=0, atol=1e-6
                )
            else:
                xs, ys, zs = ring.get_data_3d()
                tool = stage.chain(i, q[i][k])[-1]
                np.testing.assert_allclose([xs[0], ys[0], zs[0]], tool, rtol=0, atol=1e-5)
                sx, sy, sz = stage.shadows[i].get_data_3d()
                arm = stage.chain(i, q[i][k])
                np.testing.assert_allclose(np.column_stack([sx, sy]), arm[:, :2])
                assert np.all(np.asarray(sz) == 0)
        ax = fig.axes[0]
        if name == "paper":
            tops = [
                p.get_patch_transform().transform(p.get_path().vertices)[:, 1].max()
                for p in ax.patches
            ]
            assert 0.0 in tops  # the floor, up to altitude 0
        else:
            assert len(ax.collections) >= 1
    finally:
        plt.close(fig)


def test_report_embeds_the_view_of_the_best_feasible_plan(docs):
    """Catches: the report's view of another strategy than optimal when optimal is
    feasible, a view of an infeasible plan, the page not escaped into srcdoc (an
    iframe cut short at the first quote)."""
    import html as html_mod

    from colift.output.report_view import view_section

    d = docs["paper"]
    sec = view_section({"none": d, "optimal": dict(d, strategy="optimal")})
    assert "strategy <b>optimal</b>" in sec
    srcdoc = re.search(r'srcdoc="([^"]*)"', sec)
    assert srcdoc is not None
    page = html_mod.unescape(srcdoc.group(1))
    assert page.startswith("<!DOCTYPE html>") and page.endswith("</html>\n")
    assert "strategy optimal" in page and "colift-slider" in page
    sec = view_section({"none": d, "optimal": dict(d, status="infeasible")})
    assert "strategy <b>none</b>" in sec
    sec = view_section({"none": dict(d, status="infeasible")})
    assert "nothing to show" in sec and "<iframe" not in sec


def test_arms_without_readable_meshes_are_drawn_as_sticks(docs, monkeypatch, caplog):
    """Catches: a URDF whose meshes fail to load crashing the view (or drawing
    nothing), stick segments not between consecutive joint origins, the tool marker
    lost in the fallback."""
    import pinocchio as pin

    from colift.robots.spatial import scene3d as spatial_scene

    doc = docs["ur5-pair"]
    sc = scenario_of(doc)
    t, s, q = view_frames(doc)

    def unreadable(*_):
        raise ValueError("mesh file not found")

    monkeypatch.setattr(spatial_scene, "_visual", unreadable)
    with caplog.at_level("WARNING"):
        scene = sc.kind.scene3d(sc, s, q, ["#1f77b4", "#d62728"])
    assert "mesh file not found" in caplog.text and scene.meshes == ()
    parts = {p.name: p for p in scene.parts}
    ur5 = _UR5()
    r, k = sc.robots[0], t.size // 2
    qk = _joints_at(doc, r.name, t[k])
    pin.forwardKinematics(ur5.model, ur5.data, qk)
    base = np.eye(4)
    base[:3, :3] = pin.rpy.rpyToMatrix(*r.base_rpy)
    base[:3, 3] = r.base_xyz
    origins = [base[:3, 3]] + [
        (base @ ur5.data.oMi[j].homogeneous)[:3, 3] for j in range(1, ur5.model.njoints)
    ]
    for j in range(len(origins) - 1):
        seg = parts[f"{r.name}/link{j}"]
        np.testing.assert_allclose(
            seg.poses[k, :3, 3], 0.5 * (origins[j] + origins[j + 1]), rtol=0, atol=1e-9
        )
        axis = seg.poses[k, :3, 2]
        d = origins[j + 1] - origins[j]
        if np.linalg.norm(d) > 1e-9:
            np.testing.assert_allclose(axis, d / np.linalg.norm(d), rtol=0, atol=1e-9)
    _, tool = ur5.placements(r, qk)
    np.testing.assert_allclose(parts[f"{r.name}/tool"].poses[k], tool, rtol=0, atol=1e-9)
