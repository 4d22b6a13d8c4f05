"""A real-time GIF of the arms carrying the panel along a plan (matplotlib + pillow)."""

from __future__ import annotations

import logging
import math
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import ColiftError  # noqa: E402
from ..results.document import scenario_of  # noqa: E402
from ..robots.base import Stage  # noqa: E402
from .plot_style import robot_color  # noqa: E402
from .view3d import motion_slowdown  # noqa: E402

log = logging.getLogger(__name__)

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
    doc: dict[str, Any], fps: float = DEFAULT_FPS, hold: float = 0.5, slow: float | None = None
) -> bytes:
    """GIF bytes of the motion: frame ``k`` shows plan time ``t = k·d/slow``.

    ``slow = None`` (the default) plays in real time a motion of at least
    :data:`~colift.output.view3d.MIN_MOTION` (3 s) and slows a shorter one down until
    it lasts that long (:func:`~colift.output.view3d.motion_slowdown`).

    ``fps`` must be one of :data:`GIF_FPS` (:func:`check_fps`), so that ``d = 1/fps``
    is a whole number of hundredths of a second, as GIF frame delays are: with
    ``slow = 1`` the clock of the animation is the plan's clock; ``slow = 4`` plays it
    four times slower. ``hold`` seconds (of the GIF) of the final pose are appended,
    with the clock stopped at T. The robots' kind draws the scene
    (:meth:`~colift.robots.base.RobotKind.stage`).
    """
    fps = check_fps(fps)
    if doc.get("status") != "ok":
        raise ColiftError(
            f"result.status: only feasible plans can be animated, got {doc.get('status')!r}"
        )
    sc = scenario_of(doc)
    t = np.asarray(doc["t"], dtype=float)
    s = np.asarray(doc["s"], dtype=float)
    q = [np.asarray(doc["q"][r.name]) for r in sc.robots]
    T = float(t[-1])
    if slow is None:
        slow = motion_slowdown(T)
    if (
        isinstance(slow, bool)
        or not isinstance(slow, int | float)
        or not (slow > 0 and np.isfinite(slow))
    ):
        raise ColiftError(f"slow: must be a positive number, got {slow!r}")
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
    stage = sc.kind.stage(sc, s, q, [robot_color(i) for i in range(len(q))])
    speed = "real time" if slow == 1 else f"{slow:.3g}× slower than real time"
    log.info("animation: drawing %d frames", frames.size)
    title = f"{doc['scenario']!r}, strategy {doc['strategy']!r}, T = {T:.3f} s ({speed})"
    near = _nearest(doc, frames)
    keys = [] if near is None else np.flatnonzero(near[0])[:1].tolist()
    return _encode(_frames(stage, title, t, s, q, frames, T, near), d, keys)


def _nearest(doc: dict[str, Any], frames: np.ndarray) -> tuple[np.ndarray, Any, str] | None:
    """The clearance check's closest pair to draw (result ``clearance``: its
    ``nearest`` points, at ``t``): the frames nearest that time (a mask), the points and
    the label (its distance and pair); ``None`` where the result has none."""
    c = doc.get("clearance")
    if not c or c.get("nearest") is None or c.get("t") is None:
        return None
    at = np.abs(frames - float(c["t"]))
    label = f"{1000 * float(c['min']):.1f} mm\n{c['pair'][0]} – {c['pair'][1]}"
    return at <= at.min() + 1e-12, np.asarray(c["nearest"], dtype=float), label


def _frames(
    stage: Stage,
    title: str,
    t: np.ndarray,
    s: np.ndarray,
    q: list[np.ndarray],
    frames: np.ndarray,
    T: float,
    near: tuple[np.ndarray, Any, str] | None = None,
) -> list[Any]:
    """The images of ``stage`` at the plan times ``frames``, the joints and ``s``
    interpolated in ``t``; the closest pair ``near`` (:func:`_nearest`) drawn on its
    frames.

    Blitting, where the stage allows it: the static scene is rendered once, each frame
    redraws only the moving artists on a copy of it, many times faster (in the plane the
    same pixels as a full redraw; in 3-D the moving artists are drawn over the static
    scene in their own order rather than depth-sorted with it).
    """
    from PIL import Image

    fig = plt.figure(figsize=(6.4, 5.4), layout="constrained")
    ax = stage.setup(fig, title)
    canvas = fig.canvas
    if stage.blit:
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)  # type: ignore[attr-defined]
    images = []
    for k, tk in enumerate(frames):
        tk = float(tk)
        sk = float(np.interp(tk, t, s))
        qk = [np.array([np.interp(tk, t, qi[:, j]) for j in range(qi.shape[1])]) for qi in q]
        clock = f"t = {tk:6.3f} s{' (end)' if tk >= T else ''}\ns = {sk:6.3f}"
        artists = stage.pose(sk, qk, clock)
        if near is not None:
            artists += stage.mark(near[1] if near[0][k] else None, near[2])
        if stage.blit:
            canvas.restore_region(background)  # type: ignore[attr-defined]
            for artist in artists:
                ax.draw_artist(artist)
        else:
            canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba())  # type: ignore[attr-defined]
        images.append(Image.fromarray(rgba[..., :3].copy()))
    plt.close(fig)
    return images


def _encode(images: list[Any], d: float, keys: list[int] | tuple[int, ...] = ()) -> bytes:
    """The frames as one GIF with a frame delay of ``d`` seconds; the frames ``keys``
    show colours the first and last may not (the closest pair's mark)."""
    import io

    from PIL import Image

    # one palette for the whole clip (from the first and last frames, which between
    # them show every colour, and the marked one), mapped without dithering: no
    # flicker, and fast
    use = [images[k] for k in dict.fromkeys([0, len(images) - 1, *keys])]
    h = images[0].height
    strip = Image.new("RGB", (images[0].width, len(use) * h))
    for i, im in enumerate(use):
        strip.paste(im, (0, i * h))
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


def cell_picture(doc: dict[str, Any]) -> tuple[bytes, tuple[float, float]]:
    """A still PNG of the cell at the start and at the end of a feasible plan, side by
    side (drawn by the kind's stage, as the animation), and its size in px."""
    import io

    from PIL import Image

    sc = scenario_of(doc)
    t = np.asarray(doc["t"], dtype=float)
    s = np.asarray(doc["s"], dtype=float)
    q = [np.asarray(doc["q"][r.name]) for r in sc.robots]
    T = float(t[-1])
    stage = sc.kind.stage(sc, s, q, [robot_color(i) for i in range(len(q))])
    title = f"{doc['scenario']!r}: the cell at the start and at the end"
    first, last = _frames(stage, title, t, s, q, np.array([0.0, T]), T)
    both = Image.new("RGB", (first.width + last.width, first.height), "white")
    both.paste(first, (0, 0))
    both.paste(last, (first.width, 0))
    buf = io.BytesIO()
    both.save(buf, format="PNG", optimize=True)
    return buf.getvalue(), (float(both.width), float(both.height))
