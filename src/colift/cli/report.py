"""``colift report``: one self-contained HTML page for a scenario."""

from __future__ import annotations

import argparse

from ..files import atomic_write_text
from ._args import EXIT_OK, Output, add_fps, add_scenario, load

NAME = "report"
HELP = "one self-contained HTML page for a scenario"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    parser.add_argument("--out", default="report.html")
    add_fps(parser, "animation frame rate")


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out"),)


def run(args: argparse.Namespace) -> int:
    from ..output.report import build_report

    sc = load(args)
    atomic_write_text(args.out, build_report(sc, fps=args.fps), "--out")
    print(f"wrote {args.out}")
    return EXIT_OK
