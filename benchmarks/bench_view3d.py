"""The 3-D view's file size and build time, and the GIF's, per scenario.

    PYTHONPATH=src python benchmarks/bench_view3d.py [--grid 51] [--strategy optimal]
        [scenario ...]          (default: paper ur5-pair panda-pair ur10-trio)

Each scenario is planned once at ``--grid`` points (the view's frames are uniform in
time, so the grid changes little but the time to plan); then, wall time:

- ``view s``: :func:`colift.output.view3d.view_html` (the URDF meshes loaded and
  simplified on the first call of a process: the first spatial row pays for it, the
  other rows of the same model read the cache; ``cold`` marks the rows that loaded);
- ``MB``: the page's size, and its parts: ``viewer`` meshcat's inlined viewer
  (three.js), ``meshes`` the simplified meshes (stored once per model: arms of one
  model share them), ``poses`` the parts' poses at every frame (base64 float32);
- ``tris``: the triangles drawn, every arm counted (after simplification) and, in
  brackets, the URDF visual meshes' own count for the same arms;
- ``GIF s`` / ``GIF MB``: :func:`colift.output.animate.animation_gif` at its defaults
  (20 fps, slowed down to 3 s when the motion is shorter).
"""

from __future__ import annotations

import argparse
import base64
import json
import re
import time

import numpy as np

from colift import load_scenario, plan
from colift.output.animate import animation_gif
from colift.output.view3d import view_html
from colift.results.document import result_to_dict, scenario_of

SCENARIOS = ("paper", "ur5-pair", "panda-pair", "ur10-trio")


def _urdf_triangles(doc: dict) -> int:
    """The URDF visual meshes' own triangle count, summed over the robots (0 for arms
    without meshes)."""
    import pinocchio as pin

    sc = scenario_of(doc)
    total = 0
    for r in sc.robots:
        arm = getattr(r, "arm", None)
        if arm is None:
            continue
        from colift.robots.spatial.robot import robots_share_dir

        a = arm(sc.gravity)
        model = pin.buildModelFromUrdf(str(a.urdf))
        share = str(robots_share_dir().parents[1])
        geom = pin.buildGeomFromUrdf(model, str(a.urdf), pin.VISUAL, package_dirs=[share])
        total += sum(int(getattr(g.geometry, "num_tris", 0)) for g in geom.geometryObjects)
    return total


def _data(page: str) -> dict:
    """The scene's data embedded in ``page``."""
    text = re.findall(r"<script[^>]*>(.*?)</script>", page, re.S)[0]
    return json.loads(text.replace("<\\/", "</"))


def _sizes(page: str) -> tuple[float, float, float]:
    """MB of the inlined viewer, the meshes and the poses in ``page``."""
    scripts = re.findall(r"<script[^>]*>(.*?)</script>", page, re.S)
    data = _data(page)
    meshes = sum(len(m["vertices"]) + len(m["triangles"]) for m in data["meshes"])
    poses = sum(len(p["poses"]) for p in data["parts"])
    return len(scripts[1]) / 1e6, meshes / 1e6, poses / 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=list(SCENARIOS))
    ap.add_argument("--grid", type=int, default=51)
    ap.add_argument("--strategy", default="optimal")
    args = ap.parse_args()
    head = (
        f"{'scenario':<11} {'T [s]':>7} {'frames':>6} {'view s':>8} {'MB':>6} "
        f"{'viewer':>6} {'meshes':>6} {'poses':>6} {'tris (URDF)':>18} {'GIF s':>6} "
        f"{'GIF MB':>6}"
    )
    print(head)
    print("-" * len(head))
    seen: set[str] = set()
    for name in args.scenarios:
        doc = result_to_dict(plan(load_scenario(name).with_grid(args.grid), args.strategy))
        robots = scenario_of(doc).robots
        models = {getattr(r, "model", None) or getattr(r, "urdf", None) for r in robots}
        cold = any(m and m not in seen for m in models)
        seen |= {m for m in models if m}
        t0 = time.perf_counter()
        page = view_html(doc)
        tv = time.perf_counter() - t0
        data = _data(page)
        per_mesh = [
            np.frombuffer(base64.b64decode(m["triangles"]), np.uint32).size // 3
            for m in data["meshes"]
        ]
        tris = sum(per_mesh[p["mesh"]] for p in data["parts"] if p["shape"] == "mesh")
        viewer, meshes, poses = _sizes(page)
        t0 = time.perf_counter()
        gif = animation_gif(doc)
        tg = time.perf_counter() - t0
        print(
            f"{name:<11} {doc['traversal_time']:>7.4f} {len(data['t']):>6} "
            f"{tv:>6.2f}{' c' if cold else '  '} {len(page.encode()) / 1e6:>6.2f} {viewer:>6.2f} "
            f"{meshes:>6.2f} {poses:>6.2f} {tris:>8} ({_urdf_triangles(doc):>7}) {tg:>6.2f} "
            f"{len(gif) / 1e6:>6.2f}"
        )
    print("c: the first row of its robot model (meshes loaded and simplified in this process)")


if __name__ == "__main__":
    main()
