"""``colift ik``: each robot's joint angles at one point of the path, as ``q_init`` lines.

The joint path is the one a plan uses: the IK from each robot's ``q_init`` at ``s = 0``,
continued along the path to ``--s``. Its lines paste into the scenario's ``[[robots]]``
tables (docs/scenarios.md, "Choosing q_init").
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..fields import toml_value
from ._args import EXIT_OK, Output

NAME = "ik"
HELP = "print each robot's IK solution at one path point as a q_init line"


def path_point(value: str) -> float:
    """An argparse type: a path parameter ``s`` in [0, 1]."""
    try:
        v = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"s must be a number in [0, 1], got {value!r}") from None
    if not (math.isfinite(v) and 0.0 <= v <= 1.0):
        raise argparse.ArgumentTypeError(f"s must be a number in [0, 1], got {value!r}")
    return v


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scenario", help="embedded scenario name (e.g. paper) or a TOML path")
    parser.add_argument(
        "--s",
        type=path_point,
        default=0.0,
        help="the path parameter in [0, 1] (default 0, where q_init seeds the IK)",
    )


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return ()


def ik_lines(scenario: str, s: float) -> list[str]:
    """The lines :func:`run` prints: a comment, then ``q_init = [...]  # NAME`` per robot
    (angles rounded to 1e-6 rad)."""
    from ..scenario import load_scenario

    sc = load_scenario(scenario)
    _, _, joints = sc.kind.sample(sc, np.array([s]))
    lines = [f"# colift ik: scenario {sc.name!r} at s={s:g}: the joint path a plan uses"]
    for rob, jp in zip(sc.robots, joints, strict=True):
        q = [round(v, 6) for v in np.asarray(jp.q[0], dtype=float).tolist()]
        lines.append(f"q_init = {toml_value(q)}  # {rob.name}")
    return lines


def run(args: argparse.Namespace) -> int:
    print("\n".join(ik_lines(args.scenario, args.s)))
    return EXIT_OK
