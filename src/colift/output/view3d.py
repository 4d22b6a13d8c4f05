"""An interactive 3-D view of a plan: one self-contained offline HTML page.

The page inlines meshcat's bundled viewer (three.js with orbit controls, lights, a
grid, its scene tree: ``meshcat/viewer/dist/main.min.js`` of the ``meshcat`` package,
no meshcat-server), the kind's scene (:meth:`~colift.robots.base.RobotKind.scene3d`:
meshes, shapes and their poses at every frame, as base64 float32 arrays) and a small
script (``view3d.js``) that adds a floor with shadows, the panel's path, a time slider
and play/pause. Nothing is fetched from the network.

In the page, ``window.colift`` is the view's API (what the tests drive): ``show(k)``
shows frame ``k``, ``matrix(name)`` is a part's pose (column-major 4×4, the kind's world
frame) as drawn, ``frames``, ``t`` and ``s`` the frames' times and path parameters.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..core.shapes import Obstacle
from ..errors import ColiftError
from ..results.document import scenario_of
from ..robots.scene3d import Part3D, Scene3D, static
from .plot_style import robot_color

__all__ = ["MIN_MOTION", "motion_slowdown", "view_frames", "view_html"]

#: frames per second of plan time, and the fewest and most frames of a view
FRAME_RATE, MIN_FRAMES, MAX_FRAMES = 120.0, 121, 601
#: the shortest a motion plays by default [s] (in the view and the GIF)
MIN_MOTION = 3.0
#: the page's playback speeds besides the default one (fractions of real time)
SPEEDS = (1.0, 0.5, 0.25, 0.1)


#: how deep an obstacle of a cell in a plane is drawn (out of its plane), and how thick
#: the cell's floor [m] (for show: the check's floor is a half-space)
PLANE_DEPTH, FLOOR_T = 0.3, 0.01
#: how far the drawn floor reaches beyond everything else [m]
FLOOR_MARGIN = 0.3
OBSTACLE_COLOR, FLOOR_COLOR = "#c0392b", "#8d6e63"


def _obstacle_size(o: Obstacle, axes: int) -> tuple[str, tuple[float, ...]]:
    """The drawn shape and size of a scenario's obstacle (:class:`Part3D`'s): in a
    plane (``axes == 2``) a rectangle is a box and a disc a cylinder along its ``z``,
    both :data:`PLANE_DEPTH` deep."""
    if o.shape == "box":
        size = tuple(float(v) for v in o.size)
        return "box", size if axes == 3 else (*size[:2], PLANE_DEPTH)
    if o.shape == "sphere" and axes == 3:
        return "sphere", (float(o.radius),)
    if axes == 3:
        return "cylinder", (float(o.radius), float(o.length))
    return "cylinder", (float(o.radius), PLANE_DEPTH)


def _obstacle_parts(
    obstacles: Sequence[Obstacle], floor: float | None, axes: int, scene: Scene3D
) -> list[Part3D]:
    """The scenario's obstacles at their poses (``obstacles/NAME``) and its floor
    (``obstacles/floor``: a slab whose top is the floor, ``z = floor`` in space, ``y =
    floor`` in a plane, reaching :data:`FLOOR_MARGIN` beyond the scene)."""
    parts = []
    for o in obstacles:
        shape, size = _obstacle_size(o, axes)
        parts.append(
            Part3D(
                f"obstacles/{o.name}", shape, static(o.transform), OBSTACLE_COLOR, size, opacity=0.6
            )
        )
    if floor is None:
        return parts
    P = np.concatenate([scene.path] + [p.poses[:, :3, 3] for p in (*scene.parts, *parts)])
    lo, hi = P.min(axis=0) - FLOOR_MARGIN, P.max(axis=0) + FLOOR_MARGIN
    up = axes - 1  # the vertical axis of the kind's frame: z in space, y in a plane
    centre = 0.5 * (lo + hi)
    centre[up] = float(floor) - 0.5 * FLOOR_T
    size = hi - lo
    size[up] = FLOOR_T
    if axes == 2:
        centre[2], size[2] = 0.0, PLANE_DEPTH
    T = np.eye(4)
    T[:3, 3] = centre
    parts.append(
        Part3D(
            "obstacles/floor",
            "box",
            static(T),
            FLOOR_COLOR,
            tuple(float(v) for v in size),
            opacity=0.35,
        )
    )
    return parts


def motion_slowdown(T: float) -> float:
    """The default slow-motion factor: 1, or what makes a motion of ``T`` [s] last
    :data:`MIN_MOTION`."""
    return max(1.0, MIN_MOTION / T) if T > 0 else 1.0


def view_frames(doc: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The view's frames of a feasible plan: times ``t`` (F,) uniform on ``[0, T]``,
    ``s`` (F,) and each robot's joints (F, nj), interpolated linearly in ``t`` between
    the plan's grid points (as the GIF's are)."""
    if doc.get("status") != "ok":
        raise ColiftError(
            f"result.status: only feasible plans can be viewed, got {doc.get('status')!r}"
        )
    sc = scenario_of(doc)
    t = np.asarray(doc["t"], dtype=float)
    s = np.asarray(doc["s"], dtype=float)
    T = float(t[-1])
    F = int(np.clip(math.ceil(T * FRAME_RATE) + 1, MIN_FRAMES, MAX_FRAMES))
    tf = np.linspace(0.0, T, F)
    q = []
    for r in sc.robots:
        qi = np.asarray(doc["q"][r.name], dtype=float)
        q.append(np.column_stack([np.interp(tf, t, qi[:, j]) for j in range(qi.shape[1])]))
    return tf, np.interp(tf, t, s), q


def _b64(a: np.ndarray, dtype: Any) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=dtype).tobytes()).decode("ascii")


def _bounds(scene: Scene3D, parts: Sequence[Part3D]) -> tuple[list[float], float]:
    """Centre and radius [m] of everything drawn, in the viewer's frame."""
    pts = [scene.path] + [p.poses[:, :3, 3] for p in parts]
    P = np.concatenate(pts)
    P = P @ scene.display[:3, :3].T + scene.display[:3, 3]
    lo, hi = P.min(axis=0), P.max(axis=0)
    lo[2] = min(lo[2], 0.0)
    return [float(v) for v in 0.5 * (lo + hi)], float(max(0.5 * np.linalg.norm(hi - lo), 0.3))


def _payload(
    doc: dict[str, Any], obstacles: Sequence[Obstacle], floor: float | None
) -> dict[str, Any]:
    """What the page's script reads: the frames, the meshes, the parts and their poses."""
    sc = scenario_of(doc)
    tf, sf, q = view_frames(doc)
    colors = [robot_color(i) for i in range(len(sc.robots))]
    scene = sc.kind.scene3d(sc, sf, q, colors)
    parts = list(scene.parts) + _obstacle_parts(obstacles, floor, sc.kind.obstacle_axes, scene)
    centre, radius = _bounds(scene, parts)
    T = float(tf[-1])
    return {
        "title": f"{doc['scenario']} · strategy {doc['strategy']} · T = {T:.4f} s",
        "T": T,
        "t": [round(float(v), 6) for v in tf],
        "s": [round(float(v), 6) for v in sf],
        "slow": motion_slowdown(T),
        "speeds": list(SPEEDS),
        "display": [float(v) for v in scene.display.T.ravel()],
        "centre": centre,
        "camera": [float(v) for v in scene.camera],
        "radius": radius,
        "path": _b64(scene.path, np.float32),
        "robots": [{"name": r.name, "color": c} for r, c in zip(sc.robots, colors, strict=True)],
        "meshes": [
            {"vertices": _b64(m.vertices, np.float32), "triangles": _b64(m.triangles, np.uint32)}
            for m in scene.meshes
        ],
        "parts": [
            {
                "name": p.name,
                "shape": p.shape,
                "size": list(p.size),
                "mesh": p.mesh,
                "color": p.color,
                "opacity": p.opacity,
                # column-major per frame, as three.js reads a Matrix4
                "poses": _b64(np.transpose(p.poses, (0, 2, 1)).reshape(-1), np.float32),
            }
            for p in parts
        ],
    }


def _asset(package: str, name: str) -> str:
    """A file of an installed package, read without importing the package (meshcat's
    ``__init__`` imports its ZeroMQ server)."""
    spec = importlib.util.find_spec(package)
    if spec is None or not spec.submodule_search_locations:
        raise ColiftError(
            f"3-D view: the package {package!r} is not installed (pip install {package})"
        )
    return (Path(list(spec.submodule_search_locations)[0]) / name).read_text(encoding="utf-8")


def view_html(
    doc: dict[str, Any], obstacles: Sequence[Obstacle] = (), floor: float | None = None
) -> str:
    """The interactive 3-D view of the plan ``doc`` (a result document), with the fixed
    ``obstacles`` (a scenario's :class:`~colift.core.shapes.Obstacle`, e.g. the plan's
    own ``scenario_of(doc).obstacles``) and the ``floor`` height (``None``: none
    drawn), as one self-contained HTML page (no network needed).

    Raises
    ------
    ColiftError
        An infeasible plan (nothing to show), an obstacle that is not an ``Obstacle``.
    """
    for k, o in enumerate(obstacles):
        if not isinstance(o, Obstacle):
            raise ColiftError(f"obstacles[{k}]: must be an Obstacle, got {type(o).__name__}")
    payload = _payload(doc, obstacles, floor)
    viewer = _asset("meshcat", "viewer/dist/main.min.js").replace("</script", "<\\/script")
    script = (Path(__file__).parent / "view3d.js").read_text(encoding="utf-8")
    data = json.dumps(payload, separators=(",", ":")).replace("</", "<\\/")
    title = html.escape(payload["title"])
    return (
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{title}</title><style>{_CSS}</style></head><body>"
        f"<div id='colift-pane'></div><div id='colift-title'>{title}<span id='colift-legend'>"
        "</span></div><div id='colift-bar'><button id='colift-play' type='button'>"
        "&#9654; play</button><input id='colift-slider' type='range' min='0' value='0' "
        "step='1' aria-label='time'><span id='colift-clock'></span><select "
        "id='colift-speed' aria-label='speed'></select></div>"
        f"<script type='application/json' id='colift-scene'>{data}</script>"
        f"<script>{viewer}</script><script>{script}</script></body></html>\n"
    )


_CSS = (
    "body{margin:0;font:14px system-ui,sans-serif;overflow:hidden}"
    "#colift-pane{width:100vw;height:100vh}"
    "#colift-title{position:fixed;left:8px;top:6px;background:#fffc;padding:4px 8px;"
    "border-radius:4px;max-width:60vw}"
    "#colift-legend span{margin-left:10px;white-space:nowrap}"
    "#colift-bar{position:fixed;left:0;right:0;bottom:0;display:flex;gap:8px;"
    "align-items:center;padding:6px 10px;background:#fffd;flex-wrap:wrap}"
    "#colift-slider{flex:1;min-width:150px}"
    "#colift-clock{font-family:monospace;white-space:pre}"
    # meshcat's "Open Controls" bar (245 px, top right) would cover the title on a phone
    "@media (max-width:640px){#colift-title{top:30px;max-width:calc(100vw - 32px)}}"
)
