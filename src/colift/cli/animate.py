"""``colift animate``: a real-time GIF of the motion."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import ColiftError
from ..results.document import read_result
from ._args import EXIT_OK, Output, add_fps, positive

NAME = "animate"
HELP = "a real-time GIF of the motion"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result")
    parser.add_argument("--out", default="motion.gif")
    add_fps(parser)
    parser.add_argument(
        "--slow",
        type=positive("slow"),
        default=1.0,
        help="slow-motion factor: 4 plays the motion 4 times slower (default 1, real time)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out"),)


def run(args: argparse.Namespace) -> int:
    from ..files import atomic_write_bytes
    from ..output.animate import animation_gif

    if not str(args.out).lower().endswith(".gif") and Path(args.out).suffix:
        raise ColiftError(f"--out: an animation is a GIF: use a .gif name, got {args.out!r}")
    doc = read_result(args.result)
    atomic_write_bytes(args.out, animation_gif(doc, fps=args.fps, slow=args.slow), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK
