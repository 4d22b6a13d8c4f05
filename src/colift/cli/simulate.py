"""``colift simulate``: replay a plan in MuJoCo and judge it."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any, Literal

from ..results.document import read_result, scenario_of, write_json
from ._args import EXIT_FAILED, EXIT_OK, Output, positive
from .text import payload_text, sim_payloads_report, sim_report

NAME = "simulate"
HELP = "replay a plan in MuJoCo and judge it"


def payload_choice(value: str) -> int | str:
    """An argparse type: ``all`` or a payload index, an integer >= 0."""
    if value == "all":
        return value
    try:
        k = int(value)
    except ValueError:
        k = -1
    if k < 0 or str(k) != value.strip().lstrip("+"):
        raise argparse.ArgumentTypeError(
            f"payload must be 'all' or a payload index (an integer >= 0), got {value!r}"
        )
    return k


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
    parser.add_argument(
        "--payload",
        type=payload_choice,
        default=0,
        help="the panel carried: K, the plan's K-th payload (its mass, COM and inertia in "
        "the scene, its own feed-forward torques), or all of them in turn (default 0, "
        "the nominal)",
    )
    parser.add_argument(
        "--no-contacts",
        action="store_true",
        help="do not measure the clearance check's pairs on the replay (MuJoCo's distances)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return () if args.output is None else (Output(args.output, "--output"),)


def run(args: argparse.Namespace) -> int:
    doc = read_result(args.result)
    return run_simulation(
        doc, args.feedback, args.output, args.time_scale, args.payload, not args.no_contacts
    )


def run_simulation(
    doc: dict,
    feedback: Literal["none", "pd"],
    output: str | None,
    time_scale: float = 1.0,
    payload: int | str = 0,
    contacts: bool = True,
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
    payload
        The plan's payload carried (0: the nominal), or ``"all"``: each in turn.
    contacts
        Measure the clearance check's pairs on the replay (MuJoCo's distances).

    Returns
    -------
    int
        The exit status: 0 if every check passed (for every payload), else 1.
    """
    from ..output.simulate import SimSettings, payload_to_replay, simulate, simulate_payloads

    settings = SimSettings(feedback=feedback, time_scale=time_scale, contacts=contacts)
    count = 1
    if doc.get("status") == "ok":  # else simulate refuses the plan itself
        count = len(scenario_of(doc).payloads)
        if payload != "all":
            payload_to_replay(scenario_of(doc), payload, "--payload")
    if payload == "all":
        sims = simulate_payloads(doc, settings)
        print(sim_payloads_report(sims))
        body: dict[str, Any] = {
            "passed": all(sim.passed for sim in sims),
            "settings": dataclasses.asdict(settings),
            "payloads": [_run_doc(sim, True) for sim in sims],
        }
    else:
        sim = simulate(doc, settings, payload)
        sims = (sim,)
        if count > 1:
            print(f"payload {sim.index} of the plan's {count}: {payload_text(sim.payload)}")
        print(sim_report(sim))
        body = _run_doc(sim, count > 1, dataclasses.asdict(settings))
    if output is not None:
        write_json(output, body, "--output")
        print(f"  wrote {output}")
    return EXIT_OK if all(sim.passed for sim in sims) else EXIT_FAILED


def _run_doc(sim: Any, with_payload: bool, settings: dict | None = None) -> dict[str, Any]:
    """One replay as the ``--output`` JSON writes it (with its payload where the plan
    holds several, and the settings when given)."""
    out: dict[str, Any] = {
        "passed": sim.passed,
        "checks": sim.checks,
        "final_state": sim.final_state,
        **({} if settings is None else {"settings": settings}),
        "mujoco_warnings": list(sim.warnings),
        "contacts": None if sim.contacts is None else sim.contacts.as_dict(),
        "series": sim.series,
    }
    if with_payload:
        out = {"payload": {"index": sim.index, **sim.payload.as_dict()}, **out}
    return out
