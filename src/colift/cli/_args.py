"""What the verbs share: exit status, the parser class, argument types and builders.

Each builder adds one argument (or one group of arguments) the same way to every verb
that takes it, with one help text and one error message.
"""

from __future__ import annotations

import argparse
import math
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NamedTuple, NoReturn, Protocol

from ..errors import ColiftError
from ..scenario import MAX_GRID_POINTS, Scenario, load_scenario
from ..strategies import strategy_names

__all__ = [
    "EXIT_ERROR",
    "EXIT_FAILED",
    "EXIT_OK",
    "FPS_HELP",
    "ArgumentParser",
    "Output",
    "Verb",
    "add_fps",
    "add_scenario",
    "add_strategy",
    "floats",
    "fps",
    "grid",
    "interrupted_by_term",
    "load",
    "positive",
    "strategy",
]

EXIT_OK, EXIT_FAILED, EXIT_ERROR = 0, 1, 2

FPS_HELP = "1, 2, 4, 5, 10, 20, 25 or 50 (GIF frames last whole 1/100 s)"


class ArgumentParser(argparse.ArgumentParser):
    """A parser whose errors are one :class:`~colift.errors.ColiftError` line."""

    def error(self, message: str) -> NoReturn:  # one line, no usage dump
        # the top-level parser's name is already the "colift: error:" prefix
        raise ColiftError(message if self.prog == "colift" else f"{self.prog}: {message}")


class Output(NamedTuple):
    """A path a verb will write, checked before any work (:func:`colift.cli.main`)."""

    path: str
    #: the option that named it, as the error message names it
    field: str
    #: a directory files are written into (else one file)
    directory: bool = False


class Verb(Protocol):
    """What a verb module (``colift.cli.plan``…) defines."""

    NAME: str
    HELP: str

    def add_arguments(self, parser: argparse.ArgumentParser) -> None: ...

    def outputs(self, args: argparse.Namespace) -> tuple[Output, ...]:
        """The paths ``run`` will write, checked before it is called."""
        ...

    def run(self, args: argparse.Namespace) -> int:
        """Do the work; the exit status (0 ok, 1 failed; bad input raises)."""
        ...


# ---------------------------------------------------------------- types


def strategy(value: str) -> str:
    """An argparse type: the name of a load-distribution strategy."""
    if value not in strategy_names():
        raise argparse.ArgumentTypeError(
            f"unknown strategy {value!r} (choose from: {', '.join(strategy_names())})"
        )
    return value


def grid(value: str) -> int:
    """An argparse type: a number of grid points, 3 to ``MAX_GRID_POINTS``."""
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"grid must be an integer, got {value!r}") from None
    if n < 3:
        raise argparse.ArgumentTypeError(f"grid must be at least 3, got {n}")
    if n > MAX_GRID_POINTS:
        raise argparse.ArgumentTypeError(f"grid must be at most {MAX_GRID_POINTS}, got {n}")
    return n


def floats(value: str) -> list[float]:
    """An argparse type: comma-separated limits, each ``>= 0`` or ``inf``."""
    out = []
    for part in value.split(","):
        try:
            v = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated numbers, got {part!r}"
            ) from None
        if math.isnan(v) or v < 0:
            raise argparse.ArgumentTypeError(f"limits must be >= 0 or inf, got {part!r}")
        out.append(v)
    return out


def positive(name: str) -> Callable[[str], float]:
    """An argparse type: a positive, finite number."""

    def parse(value: str) -> float:
        try:
            v = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {value!r}") from None
        if not (v > 0 and math.isfinite(v)):
            raise argparse.ArgumentTypeError(f"{name} must be positive, got {value!r}")
        return v

    return parse


def fps(value: str) -> float:
    """An argparse type: a frame rate a GIF can show (:func:`colift.output.animate.check_fps`)."""
    from ..output.animate import check_fps

    try:
        v = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"fps must be a number, got {value!r}") from None
    try:
        return check_fps(v, given=repr(value))
    except ColiftError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


# ---------------------------------------------------------------- signals


@contextmanager
def interrupted_by_term() -> Iterator[None]:
    """While a long verb runs, SIGTERM stops it as Ctrl-C does (its ``finally`` blocks
    run: the rows so far written, a cluster closed and its scratch space removed)."""

    def stop(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    try:
        saved = signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread: leave the signal alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, saved)


# ---------------------------------------------------------------- builders


def add_scenario(parser: argparse.ArgumentParser) -> None:
    """``SCENARIO``, ``--grid``, ``--no-refine`` and ``--no-collision-check``: what
    :func:`load` reads."""
    parser.add_argument("scenario", help="embedded scenario name (e.g. paper) or a TOML path")
    parser.add_argument("--grid", type=grid, default=None, help="grid points (default: scenario)")
    parser.add_argument(
        "--no-refine",
        action="store_true",
        help="plan on the uniform grid only: no refinement where the continuous-time "
        "check finds a limit exceeded between grid points (the check still runs)",
    )
    parser.add_argument(
        "--no-collision-check",
        action="store_true",
        help="do not check the clearance between the arms, the panel and the obstacles "
        "along the plan ([planner] collision_check = false)",
    )


def load(args: argparse.Namespace) -> Scenario:
    """The scenario of :func:`add_scenario`'s arguments, with its grid and refinement."""
    sc = load_scenario(args.scenario)
    sc = sc.with_grid(args.grid) if args.grid is not None else sc
    if getattr(args, "no_collision_check", False):
        sc = sc.with_planner(collision_check=False)
    return sc.with_planner(refine=False) if args.no_refine else sc


def add_strategy(parser: argparse.ArgumentParser) -> None:
    """``--strategy`` (default ``none``)."""
    parser.add_argument(
        "--strategy",
        type=strategy,
        default="none",
        help=f"load distribution: {', '.join(strategy_names())} (default none)",
    )


def add_fps(parser: argparse.ArgumentParser, what: str = "frame rate") -> None:
    """``--fps`` of an animation (default 20)."""
    parser.add_argument("--fps", type=fps, default=20.0, help=f"{what}: {FPS_HELP} (default 20)")
