"""``colift plot``: the figures of a result (PNG and SVG)."""

from __future__ import annotations

import argparse

from ..errors import ColiftError
from ..results.document import read_result
from ._args import EXIT_OK, Output

NAME = "plot"
HELP = "figures of a result (PNG and SVG)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result")
    parser.add_argument("--out", required=True, help="output directory")


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out", directory=True),)


def run(args: argparse.Namespace) -> int:
    from ..output.plot import write_figures

    doc = read_result(args.result)
    if doc["status"] != "ok":  # as simulate and animate: no figures of a failed plan
        raise ColiftError(
            f"result.status: only feasible plans can be plotted, got {doc['status']!r} "
            f"({doc.get('message', '')})"
        )
    paths = write_figures(doc, args.out)
    print(f"wrote {len(paths)} files to {args.out}: " + ", ".join(sorted({p.stem for p in paths})))
    return EXIT_OK
