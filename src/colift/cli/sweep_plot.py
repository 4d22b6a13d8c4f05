"""``colift sweep-plot``: the figures of a sweep file (PNG and SVG)."""

from __future__ import annotations

import argparse

from ..errors import ColiftError
from ..study.table import read_rows
from ._args import EXIT_OK, Output

#: the most rows a figure draws (each is read as a dict, about 1 kB)
MAX_PLOT_ROWS = 200_000

NAME = "sweep-plot"
HELP = "figures of a sweep file: T against each field, a heat map, the Pareto front"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result", help="the Parquet file of colift sweep")
    parser.add_argument("--out", required=True, help="output directory")


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return (Output(args.out, "--out", directory=True),)


def run(args: argparse.Namespace) -> int:
    rows, meta = read_rows(args.result, "result", max_rows=MAX_PLOT_ROWS)
    if not rows:
        raise ColiftError(f"result: {args.result!r} holds no rows yet")
    from ..output.plot_sweep import write_sweep_figures

    paths = write_sweep_figures(rows, meta["fields"], args.out)
    print(f"wrote {len(paths)} files to {args.out}: " + ", ".join(sorted({p.stem for p in paths})))
    return EXIT_OK
