"""The ``colift`` command: a thin ``main(argv)`` over the library.

One module per verb (:data:`COMMANDS`), each with ``NAME``, ``HELP``,
``add_arguments(parser)``, ``outputs(args)`` (the paths it will write, checked here
before any work) and ``run(args) -> int``; the arguments they share are built in
:mod:`colift.cli._args`, the text they print in :mod:`colift.cli.text`.

Every :class:`~colift.errors.ColiftError` becomes one line on stderr and exit
status 2; an infeasible plan is reported, written, and exits with status 1.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import sys
from collections.abc import Iterator, Sequence

from ..errors import ColiftError
from ..files import check_writable, check_writable_dir, is_stdout
from ..scenario import embedded_names
from . import (
    animate,
    compare,
    export,
    ik,
    layout,
    plan,
    plot,
    report,
    scenario,
    simulate,
    sweep,
    sweep_plot,
    tradeoff,
)
from ._args import EXIT_ERROR, EXIT_FAILED, EXIT_OK, ArgumentParser, Verb
from ._progress import progress
from .text import _fuzzy_lines as _fuzzy_lines
from .text import scenario_line, sim_report, summary

__all__ = [
    "COMMANDS",
    "EXIT_ERROR",
    "EXIT_FAILED",
    "EXIT_OK",
    "build_parser",
    "main",
    "scenario_line",
    "sim_report",
    "summary",
]

#: the verbs, in the order ``colift --help`` lists them
COMMANDS: tuple[Verb, ...] = (
    plan,
    simulate,
    compare,
    tradeoff,
    sweep,
    layout,
    plot,
    sweep_plot,
    animate,
    report,
    export,
    scenario,
    ik,
)
_VERBS: dict[str, Verb] = {v.NAME: v for v in COMMANDS}


def _description() -> str:
    return (
        "colift plans the fastest motion of two or more robot arms carrying one panel together "
        "along a given path, within the arms' joint torque limits (Cho & Kim). It can "
        "check the plan in the MuJoCo physics simulator and draw figures, animations "
        "and an HTML report. Embedded scenarios: "
        + ", ".join(embedded_names())
        + "; any other scenario is a TOML file (colift scenario show paper prints one)."
    )


def build_parser() -> argparse.ArgumentParser:
    """The ``colift`` parser: one subparser per verb of :data:`COMMANDS`."""
    from ..version import __version__

    p = ArgumentParser(prog="colift", description=_description())
    p.add_argument("--version", action="version", version=f"colift {__version__}")
    p.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="log each phase and its time to stderr (on a terminal, a status line shows "
        "progress without -v)",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=ArgumentParser)
    for verb in COMMANDS:
        verb.add_arguments(sub.add_parser(verb.NAME, help=verb.HELP))
    return p


#: the arguments that name a command's inputs, and those that name what it writes
_INPUTS = ("scenario", "result")
_OUTPUTS = {"output": "--output", "out": "--out", "plots": "--plots"}


def _check_destinations(verb: Verb, args: argparse.Namespace) -> None:
    """Reject an unwritable output path, or one that is the command's own input (the same
    file, by device and inode: a link or another spelling included), before planning or
    rendering anything."""
    _refuse_overwriting_inputs(args)
    for out in verb.outputs(args):
        (check_writable_dir if out.directory else check_writable)(out.path, out.field)


def _refuse_overwriting_inputs(args: argparse.Namespace) -> None:
    inputs = {}
    for key in _INPUTS:
        path = getattr(args, key, None)
        if isinstance(path, str):
            try:
                st = os.stat(path)
            except OSError:
                continue  # a scenario's name, or a missing file the verb reports
            inputs[(st.st_dev, st.st_ino)] = path
    for key, option in _OUTPUTS.items():
        path = getattr(args, key, None)
        if not isinstance(path, str):
            continue
        try:
            st = os.stat(path)
        except OSError:
            continue
        same = inputs.get((st.st_dev, st.st_ino))
        if same is not None:
            raise ColiftError(
                f"{option} {path!r}: is the input {same!r} itself; refusing to replace it"
            )


def _data_on_stdout(args: argparse.Namespace) -> bool:
    """Whether the file the command writes (``--output``, ``--out``) is standard output."""
    paths = (getattr(args, key, None) for key in ("output", "out"))
    return any(isinstance(p, str) and p != "" and is_stdout(p) for p in paths)


@contextlib.contextmanager
def _report_on_stderr(on: bool) -> Iterator[None]:
    """While ``on``, what the command prints for the reader goes to stderr: the data it
    writes to ``/dev/stdout`` (straight into descriptor 1) is then the whole of stdout,
    so ``colift plan paper -o /dev/stdout | jq`` works."""
    if not on:
        yield
        return
    saved, sys.stdout = sys.stdout, sys.stderr
    try:
        yield
    finally:
        sys.stdout = saved


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit status (0 ok, 1 plan failed, 2 bad input)."""
    try:
        args = build_parser().parse_args(argv)
        logging.basicConfig(level=logging.WARNING, format="colift: %(message)s")
        verb = _VERBS[args.command]
        _check_destinations(verb, args)
        with progress(args.verbose), _report_on_stderr(_data_on_stdout(args)):
            code: int = verb.run(args)  # -v: the library's log; a terminal: a status line
        sys.stdout.flush()  # a closed pipe shows here, inside the handlers below
        return code
    except ColiftError as exc:
        print(f"colift: error: {exc}", file=sys.stderr)
        return EXIT_ERROR
    except RecursionError:
        # a last guard: some input nested deeper than any reader checks for
        print("colift: error: input nested too deeply (recursion limit reached)", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("colift: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`colift plan paper | head`): stop quietly, as Unix tools
        # do; point stdout at /dev/null so that the interpreter's final flush is silent
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141  # 128 + SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
