"""A real-time GIF of the arms carrying the panel along a plan (matplotlib + pillow)."""

from __future__ import annotations

import math
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import ColiftError  # noqa: E402
from ..results.document import scenario_of  # noqa: E402
from ..robots.planar.kinematics import forward_kinematics  # noqa: E402
from ..robots.planar.path import sample_path  # noqa: E402
from .plot import robot_color  # noqa: E402

__all__ = ["DEFAULT_FPS", "GIF_FPS", "animation_gif", "check_fps"]

#: the most frames one animation may have (memory and time grow with them: the
#: palette-mapped frames are held until the GIF is written)
MAX_FRAMES = 3000

#: the one default frame rate of ``colift animate`` and ``colift report``
DEFAULT_FPS = 20.0

#: the frame rates a GIF shows exactly: its frame delays are whole hundredths of a
#: second, and delays below 2/100 s are slowed down by browsers, so ``100/fps`` must
#: be a whole number from 2 to 100
GIF_FPS = (1.0, 2.0, 4.0, 5.0, 10.0, 20.0, 25.0, 50.0)


def check_fps(fps: object, given: str | None = None) -> float:
    """``fps`` as a float if a GIF can play it exactly (:data:`GIF_FPS`), else raise.

    ``given`` is how the user wrote the value (e.g. the command-line text), for the
    message.

    Raises
    ------
    ColiftError
        Naming the value and the frame rates allowed.
    """
    if isinstance(fps, bool) or not isinstance(fps, int | float) or float(fps) not in GIF_FPS:
        allowed = ", ".join(f"{v:g}" for v in GIF_FPS)
        raise ColiftError(
            f"fps: must be one of {allowed} (a GIF frame lasts a whole number of "
            f"hundredths of a second, at least 2), got {given or repr(fps)}"
        )
    return float(fps)


def animation_gif(
    doc: dict[str, Any], fps: float = DEFAULT_FPS, hold: float = 0.5, slow: float = 1.0
) -> bytes:
    """GIF bytes of the motion: frame ``k`` shows plan time ``t = k·d/slow``.

    ``fps`` must be one of :data:`GIF_FPS` (:func:`check_fps`), so that ``d = 1/fps``
    is a whole number of hundredths of a second, as GIF frame delays are: with
    ``slow = 1`` the clock of the animation is the plan's clock; ``slow = 4`` plays it
    four times slower. ``hold`` seconds (of the GIF) of the final pose are appended,
    with the clock stopped at T.
    """
    fps = check_fps(fps)
    if doc.get("status") != "ok":
        raise ColiftError(
            f"result.status: only feasible plans can be animated, got {doc.get('status')!r}"
        )
    if not slow > 0 or not np.isfinite(slow):
        raise ColiftError(f"slow: must be a positive number, got {slow!r}")
    sc = scenario_of(doc)
    names = [r.name for r in sc.robots]
    t = np.asarray(doc["t"], dtype=float)
    s = np.asarray(doc["s"], dtype=float)
    q = {n: np.asarray(doc["q"][n]) for n in names}
    T = float(t[-1])
    d = max(1, round(100.0 / fps)) / 100.0
    n_frames = math.floor((T * slow + hold) / d + 1e-9) + 1
    if n_frames > MAX_FRAMES:
        raise ColiftError(
            f"slow: {slow:g} x T = {T:.4g} s at {fps:g} fps would draw {n_frames} frames, "
            f"more than the limit {MAX_FRAMES} (about {MAX_FRAMES * 0.002:g} s of rendering "
            "per 1 000 frames is ~2 s; lower --slow or --fps)"
        )
    # frame k at GIF time k·d shows plan time min(k·d/slow, T): the hold freezes at T
    frames = np.minimum(np.arange(0.0, T * slow + hold + 1e-12, d) / slow, T)
    if sc.spatial:
        return _encode(_spatial_frames(doc, sc, t, s, q, frames, T, slow), d)
    X = sample_path(sc.path, s).X

    fig, ax = plt.subplots(figsize=(6.4, 5.4), layout="constrained")
    pts_all = [forward_kinematics(r, q[r.name]) for r in sc.robots]
    allxy = np.concatenate([p.reshape(-1, 2) for p in pts_all] + [X[:, :2]])
    lo, hi = allxy.min(axis=0) - 0.3, allxy.max(axis=0) + 0.3
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(min(lo[1], -0.1), hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m] (altitude)")
    ax.grid(alpha=0.3)
    ax.plot(X[:, 0], X[:, 1], color="#999999", ls="--", lw=1, label="panel COM path")
    arms = [
        ax.plot([], [], "-o", color=robot_color(i), lw=4, ms=5, label=n, animated=True)[0]
        for i, n in enumerate(names)
    ]
    for i, r in enumerate(sc.robots):
        ax.plot(*r.base, "s", color=robot_color(i), ms=10)
    (panel,) = ax.plot(
        [], [], color="#444444", lw=7, solid_capstyle="butt", label="panel", animated=True
    )
    (com,) = ax.plot([], [], "x", color="black", ms=8, animated=True)
    clock = ax.text(
        0.02,
        0.97,
        "",
        transform=ax.transAxes,
        va="top",
        fontsize=11,
        family="monospace",
        animated=True,
    )
    speed = "real time" if slow == 1 else f"{slow:g}× slower than real time"
    ax.set_title(f"{doc['scenario']!r}, strategy {doc['strategy']!r}, T = {T:.3f} s ({speed})")
    ax.legend(loc="lower right", fontsize=8)
    # the panel spans every grasp point along its x axis, 0.15 m beyond the outer ones
    gx = [r.grasp[0] for r in sc.robots]
    ends = (min(min(gx), -max(gx)) - 0.15, max(max(gx), -min(gx)) + 0.15)

    def draw(k: int) -> list[Any]:
        tk = float(frames[k])
        sk = float(np.interp(tk, t, s))
        for i, n in enumerate(names):
            qk = np.array([np.interp(tk, t, q[n][:, j]) for j in range(q[n].shape[1])])
            p = forward_kinematics(sc.robots[i], qk)[0]
            arms[i].set_data(p[:, 0], p[:, 1])
        x, y, th = sample_path(sc.path, np.array([sk])).X[0]
        d = np.array([np.cos(th), np.sin(th)])
        panel.set_data(
            [x + ends[0] * d[0], x + ends[1] * d[0]], [y + ends[0] * d[1], y + ends[1] * d[1]]
        )
        com.set_data([x], [y])
        end = " (end)" if tk >= T else ""
        clock.set_text(f"t = {tk:6.3f} s{end}\ns = {sk:6.3f}")
        return [*arms, panel, com, clock]

    # blitting: the static scene is rendered once, each frame redraws only the moving
    # artists on a copy of it (the same pixels as a full redraw, many times faster)

    from PIL import Image

    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)  # type: ignore[attr-defined]
    images = []
    for k in range(len(frames)):
        canvas.restore_region(background)  # type: ignore[attr-defined]
        for artist in draw(k):
            ax.draw_artist(artist)
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]
        images.append(Image.fromarray(rgba[..., :3].copy()))
    plt.close(fig)
    return _encode(images, d)


def _encode(images: list[Any], d: float) -> bytes:
    """The frames as one GIF with a frame delay of ``d`` seconds."""
    import io

    from PIL import Image

    # one palette for the whole clip (from the first and last frames, which between
    # them show every colour), mapped without dithering: no flicker, and fast
    strip = Image.new("RGB", (images[0].width, 2 * images[0].height))
    strip.paste(images[0], (0, 0))
    strip.paste(images[-1], (0, images[0].height))
    palette = strip.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    frames_p = [im.quantize(palette=palette, dither=Image.Dither.NONE) for im in images]
    buf = io.BytesIO()
    frames_p[0].save(
        buf,
        format="GIF",
        save_all=True,
        append_images=frames_p[1:],
        duration=round(1000 * d),
        loop=0,
    )
    return buf.getvalue()


def _spatial_frames(
    doc: dict[str, Any],
    sc: Any,
    t: np.ndarray,
    s: np.ndarray,
    q: dict[str, np.ndarray],
    frames: np.ndarray,
    T: float,
    slow: float,
) -> list[Any]:
    """Frames of a spatial plan in 3-D: each arm as the polyline through its joint
    origins (Pinocchio's placements of the URDF model) up to the tool frame, the panel
    as its box (``[object] size``, or the box of its inertia) at ``T_o(s)``."""
    import pinocchio as pin
    from PIL import Image

    from ..robots.spatial.path import sample_spatial_path

    arms = [r.arm(sc.gravity) for r in sc.robots]
    datas = [a.model.createData() for a in arms]

    def chain(i: int, qk: np.ndarray) -> np.ndarray:
        a, dat = arms[i], datas[i]
        pin.forwardKinematics(a.model, dat, qk)
        pin.updateFramePlacement(a.model, dat, a.tool_frame_id)
        pts = [np.asarray(sc.robots[i].spec.base.translation)]
        pts += [np.asarray(dat.oMi[j].translation) for j in range(1, a.model.njoints)]
        pts.append(np.asarray(dat.oMf[a.tool_frame_id].translation))
        return np.array(pts)

    size = sc.panel.box_size()
    hx, hy, hz = 0.5 * size
    corners = np.array(
        [
            [sx * hx, sy * hy, sz * hz]
            for sz in (-1, 1)
            for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))
        ]
    )
    corners = corners + np.asarray(sc.com)
    edges = [
        (0, 1),
        (1, 2),
        (2, 3),
        (3, 0),
        (4, 5),
        (5, 6),
        (6, 7),
        (7, 4),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ]

    def box(sk: float) -> np.ndarray:
        ps = sample_spatial_path(sc.path, np.array([sk]))
        return (ps.R[0] @ corners.T).T + ps.p[0]

    names = [r.name for r in sc.robots]
    path = sample_spatial_path(sc.path, s)
    allp = [path.p] + [chain(i, q[n][k]) for i, n in enumerate(names) for k in (0, len(s) // 2, -1)]
    allp += [box(0.0), box(1.0)]
    P = np.concatenate(allp)
    lo, hi = P.min(axis=0) - 0.1, P.max(axis=0) + 0.1
    lo[2] = min(lo[2], 0.0)
    half = 0.5 * float(np.max(hi - lo))
    mid = 0.5 * (lo + hi)
    fig = plt.figure(figsize=(6.4, 5.4), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(max(0.0, mid[2] - half) if lo[2] >= 0 else mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m] (up)")
    ax.view_init(elev=25, azim=-60)
    ax.plot(*path.p.T, color="#999999", ls="--", lw=1, label="panel frame path")
    lines = [
        ax.plot([], [], [], "-o", color=robot_color(i), lw=3, ms=3, label=n)[0]
        for i, n in enumerate(names)
    ]
    for i, r in enumerate(sc.robots):
        ax.plot(*[[v] for v in r.spec.base.translation], "s", color=robot_color(i), ms=8)
    panel = [ax.plot([], [], [], color="#444444", lw=2)[0] for _ in edges]
    panel[0].set_label("panel")
    clock = ax.text2D(
        0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=11, family="monospace"
    )
    speed = "real time" if slow == 1 else f"{slow:g}× slower than real time"
    ax.set_title(
        f"{doc['scenario']!r}, strategy {doc['strategy']!r}, T = {T:.3f} s ({speed})", fontsize=10
    )
    ax.legend(loc="upper right", fontsize=8)
    images = []
    for tk in frames:
        tk = float(tk)
        sk = float(np.interp(tk, t, s))
        for i, n in enumerate(names):
            qk = np.array([np.interp(tk, t, q[n][:, j]) for j in range(q[n].shape[1])])
            p = chain(i, qk)
            lines[i].set_data_3d(p[:, 0], p[:, 1], p[:, 2])
        c = box(sk)
        for ln, (a, b) in zip(panel, edges, strict=True):
            ln.set_data_3d(c[[a, b], 0], c[[a, b], 1], c[[a, b], 2])
        clock.set_text(f"t = {tk:6.3f} s{' (end)' if tk >= T else ''}\ns = {sk:6.3f}")
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())  # type: ignore[attr-defined]
        images.append(Image.fromarray(rgba[..., :3].copy()))
    plt.close(fig)
    return images
