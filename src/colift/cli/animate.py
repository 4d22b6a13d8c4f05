"""``colift animate``: the motion as a GIF, or as an interactive 3-D view (``.html``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ColiftError
from ..results.document import read_result, scenario_of
from ._args import EXIT_OK, Output, add_fps, positive

NAME = "animate"
HELP = "the motion as a GIF, or an interactive 3-D view (--out NAME.html)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result")
    parser.add_argument(
        "--out",
        default="motion.gif",
        help="NAME.gif: a GIF (default motion.gif); NAME.html: one self-contained 3-D "
        "view with a time slider and play/pause (the meshes inlined, no network)",
    )
    add_fps(parser, "GIF frame rate")
    parser.add_argument(
        "--slow",
        type=positive("slow"),
        default=None,
        help="GIF slow-motion factor: 4 plays the motion 4 times slower, 1 in real time "
        "(default: 1, or slower so that the motion lasts at least 3 s)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out"),)


def run(args: argparse.Namespace) -> int:
    from ..files import atomic_write_bytes, atomic_write_text

    suffix = Path(args.out).suffix.lower()
    if suffix not in (".gif", ".html", ".htm") and suffix:
        raise ColiftError(f"--out: an animation is a .gif or a 3-D view .html, got {args.out!r}")
    doc = read_result(args.result)
    if suffix in (".html", ".htm"):
        from ..output.view3d import view_html

        if args.slow is not None:
            raise ColiftError(
                f"--slow: sets the GIF's speed; the 3-D view has its own speed menu, "
                f"got --slow {args.slow:g} with --out {args.out!r}"
            )
        sc = scenario_of(doc)  # the cell's obstacles and floor drawn with it
        atomic_write_text(args.out, view_html(doc, sc.obstacles, sc.floor), "--out")
    else:
        from ..output.animate import animation_gif

        atomic_write_bytes(args.out, animation_gif(doc, fps=args.fps, slow=args.slow), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK
