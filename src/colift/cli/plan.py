"""``colift plan``: the time-optimal motion of a scenario, summed up (and simulated)."""

from __future__ import annotations

import argparse
import sys
from pathlib import PurePath

from ..errors import ColiftError
from ..planning.analysis import with_nominal
from ..planning.plan import plan
from ..results.document import result_to_dict, write_json
from ._args import EXIT_FAILED, EXIT_OK, Output, add_scenario, add_strategy, load
from .simulate import run_simulation
from .text import summary

NAME = "plan"
HELP = "plan the time-optimal motion of a scenario"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scenario(parser)
    add_strategy(parser)
    parser.add_argument("--output", "-o", default=None, help="write the result JSON here")
    parser.add_argument(
        "--simulate",
        action="store_true",
        help="verify the plan in MuJoCo right away (exit 1 if it fails)",
    )
    parser.add_argument(
        "--feedback",
        choices=["none", "pd"],
        default=None,
        help="with --simulate only: joint PD feedback (default none)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    if args.output is None:
        return ()
    suffix = PurePath(args.output).suffix
    if suffix.lower() not in ("", ".json"):
        raise ColiftError(
            f"--output {args.output!r}: the result is JSON: use a .json name (or none), "
            f"got {suffix!r} (colift export writes .csv/.npz)"
        )
    return (Output(args.output, "--output"),)


def run(args: argparse.Namespace) -> int:
    if args.feedback is not None and not args.simulate:
        raise ColiftError(
            f"--feedback {args.feedback}: only used with --simulate (add it or drop --feedback)"
        )
    sc = load(args)
    res = with_nominal(plan(sc, args.strategy))
    print(summary(res, args.scenario))
    doc = result_to_dict(res)
    if args.output is not None:
        write_json(args.output, doc, "--output")
        print(f"  wrote           {args.output}")
    if not res.ok:
        return EXIT_FAILED
    if args.simulate:
        try:
            return run_simulation(doc, args.feedback or "none", None)
        except ColiftError as exc:  # the plan is done (and written): not bad input
            print(f"colift: the plan was made, but it cannot be simulated: {exc}", file=sys.stderr)
            return EXIT_FAILED
    return EXIT_OK
