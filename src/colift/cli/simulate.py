"""``colift simulate``: replay a plan in MuJoCo and judge it."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Literal

from ..results.document import read_result, write_json
from ._args import EXIT_FAILED, EXIT_OK, Output, positive
from .text import sim_report

NAME = "simulate"
HELP = "replay a plan in MuJoCo and judge it"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("result", help="a result JSON written by `colift plan --output`")
    parser.add_argument("--feedback", choices=["none", "pd"], default="none")
    parser.add_argument("--output", "-o", default=None, help="write the verdict and time series")
    parser.add_argument(
        "--time-scale",
        type=positive("time scale"),
        default=1.0,
        help="replay the same torques this many times faster (negative control)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return () if args.output is None else (Output(args.output, "--output"),)


def run(args: argparse.Namespace) -> int:
    doc = read_result(args.result)
    return run_simulation(doc, args.feedback, args.output, args.time_scale)


def run_simulation(
    doc: dict,
    feedback: Literal["none", "pd"],
    output: str | None,
    time_scale: float = 1.0,
) -> int:
    """Replay a plan in MuJoCo, print the verdict table and write it.

    Parameters
    ----------
    doc
        A result document (:func:`colift.results.document.read_result`).
    feedback
        Joint PD feedback or none.
    output
        Where the verdict and the time series go as JSON (``None``: nowhere).
    time_scale
        Replay the same torques this many times faster (1: as planned).

    Returns
    -------
    int
        The exit status: 0 if every check passed, else 1.
    """
    from ..output.simulate import SimSettings, simulate

    sim = simulate(doc, SimSettings(feedback=feedback, time_scale=time_scale))
    print(sim_report(sim))
    if output is not None:
        write_json(
            output,
            {
                "passed": sim.passed,
                "checks": sim.checks,
                "final_state": sim.final_state,
                "settings": dataclasses.asdict(sim.settings),
                "mujoco_warnings": list(sim.warnings),
                "series": sim.series,
            },
            "--output",
        )
        print(f"  wrote {output}")
    return EXIT_OK if sim.passed else EXIT_FAILED
