"""``colift export``: a plan sampled at a controller rate (.csv, .npz or .json)."""

from __future__ import annotations

import argparse
import sys

from ..files import check_writable
from ..results.document import read_result
from ._args import EXIT_FAILED, EXIT_OK, Output

NAME = "export"
HELP = "sample a plan at a controller rate (.csv/.npz/.json)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result", help="a result JSON written by `colift plan --output`")
    parser.add_argument("--rate", default="500", help="samples per second [Hz] (default 500)")
    parser.add_argument(
        "--out", required=True, help="output file; .csv, .npz or .json chooses the format"
    )
    parser.add_argument(
        "--format",
        choices=["csv", "npz", "json"],
        default=None,
        help="the format, whatever the extension of --out (e.g. --out /dev/stdout)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    # --out is checked by run, after its format and --rate (still before any reading)
    return ()


def run(args: argparse.Namespace) -> int:
    from ..output.export import (
        PlanNotFeasibleError,
        check_rate,
        export_format,
        sample_plan,
        write_export,
    )

    export_format(args.out, "--out", args.format)
    rate = check_rate(args.rate, field="--rate")
    check_writable(args.out, "--out")
    doc = read_result(args.result)
    try:
        if doc["status"] == "ok":
            check_rate(rate, float(doc["traversal_time"]), field="--rate")
        traj = sample_plan(doc, rate)
    except PlanNotFeasibleError as exc:
        print(f"colift: {exc}", file=sys.stderr)
        return EXIT_FAILED
    fmt = write_export(args.out, traj, "--out", args.format)
    print(  # on stderr where the data owns stdout (the dispatcher's _report_on_stderr)
        f"wrote {args.out}: {traj.samples} samples at {rate:g} Hz over "
        f"{traj.traversal_time:.6g} s ({fmt})"
    )
    return EXIT_OK
