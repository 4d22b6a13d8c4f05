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
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..errors import ColiftError
from ..results.document import scenario_of
from ..robots.scene3d import Part3D, Scene3D, static
from .plot_style import robot_color

__all__ = ["MIN_MOTION", "Obstacle", "motion_slowdown", "view_frames", "view_html"]

#: frames per second of plan time, and the fewest and most frames of a view
FRAME_RATE, MIN_FRAMES, MAX_FRAMES = 120.0, 121, 601
#: the shortest a motion plays by default [s] (in the view and the GIF)
MIN_MOTION = 3.0
#: the page's playback speeds besides the default one (fractions of real time)
SPEEDS = (1.0, 0.5, 0.25, 0.1)


@dataclass(frozen=True)
class Obstacle:
    """A fixed obstacle in the cell: a ``box`` of edges ``size = (x, y, z)``, a
    ``sphere`` ``(r,)`` or a ``cylinder`` ``(r, h)`` along its own ``z`` [m], centred
    at ``pose`` (4, 4) in the kind's world frame; ``name`` labels it."""

    shape: Literal["box", "sphere", "cylinder"]
    size: tuple[float, ...]
    pose: Any = None
    name: str = ""

    def __post_init__(self) -> None:
        n = {"box": 3, "sphere": 1, "cylinder": 2}.get(self.shape)
        where = f"obstacle {self.name!r}" if self.name else "obstacle"
        if n is None:
            raise ColiftError(
                f"{where}.shape: must be one of box, sphere, cylinder, got {self.shape!r}"
            )
        size = np.asarray(self.size, dtype=float).ravel()
        if size.size != n or not np.all(np.isfinite(size)) or np.any(size <= 0):
            raise ColiftError(
                f"{where}.size: a {self.shape} takes {n} positive lengths [m], got {self.size!r}"
            )
        pose = np.eye(4) if self.pose is None else np.asarray(self.pose, dtype=float)
        ok = pose.shape == (4, 4) and np.all(np.isfinite(pose))
        if (
            not ok
            or not np.allclose(pose[3], [0, 0, 0, 1])
            or not np.allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-6)
        ):
            raise ColiftError(
                f"{where}.pose: must be a 4x4 rigid transform, got {np.asarray(self.pose)!r:.80}"
            )
        object.__setattr__(self, "size", tuple(float(v) for v in size))
        object.__setattr__(self, "pose", pose)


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


def _obstacle_parts(obstacles: Sequence[Obstacle]) -> list[Part3D]:
    return [
        Part3D(
            f"obstacles/{o.name or k}", o.shape, static(o.pose), "#c0392b", size=o.size, opacity=0.6
        )
        for k, o in enumerate(obstacles)
    ]


def _bounds(scene: Scene3D, parts: Sequence[Part3D]) -> tuple[list[float], float]:
    """Centre and radius [m] of everything drawn, in the viewer's frame."""
    pts = [scene.path] + [p.poses[:, :3, 3] for p in parts]
    P = np.concatenate(pts)
    P = P @ scene.display[:3, :3].T + scene.display[:3, 3]
    lo, hi = P.min(axis=0), P.max(axis=0)
    lo[2] = min(lo[2], 0.0)
    return [float(v) for v in 0.5 * (lo + hi)], float(max(0.5 * np.linalg.norm(hi - lo), 0.3))


def _payload(doc: dict[str, Any], obstacles: Sequence[Obstacle]) -> dict[str, Any]:
    """What the page's script reads: the frames, the meshes, the parts and their poses."""
    sc = scenario_of(doc)
    tf, sf, q = view_frames(doc)
    colors = [robot_color(i) for i in range(len(sc.robots))]
    scene = sc.kind.scene3d(sc, sf, q, colors)
    parts = list(scene.parts) + _obstacle_parts(obstacles)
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


def view_html(doc: dict[str, Any], obstacles: Sequence[Obstacle] = ()) -> str:
    """The interactive 3-D view of the plan ``doc`` (a result document), with the fixed
    ``obstacles``, as one self-contained HTML page (no network needed).

    Raises
    ------
    ColiftError
        An infeasible plan (nothing to show), a malformed obstacle.
    """
    for k, o in enumerate(obstacles):
        if not isinstance(o, Obstacle):
            raise ColiftError(f"obstacles[{k}]: must be an Obstacle, got {type(o).__name__}")
    payload = _payload(doc, obstacles)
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
)
