"""``colift scenario show``: inspect scenarios."""

from __future__ import annotations

import argparse
import sys

from ..scenario import load_scenario, scenario_to_toml
from ._args import EXIT_OK, ArgumentParser, Output

NAME = "scenario"
HELP = "inspect scenarios"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="scenario_command", required=True, parser_class=ArgumentParser)
    show = sub.add_parser("show", help="print the resolved scenario as TOML")
    show.add_argument("scenario")


def outputs(args: argparse.Namespace) -> tuple[Output, ...]:
    return ()


def run(args: argparse.Namespace) -> int:
    # "show" is the one subcommand (argparse has refused any other)
    sys.stdout.write(scenario_to_toml(load_scenario(args.scenario)))
    return EXIT_OK
