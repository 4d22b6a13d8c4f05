"""What the library logs, on stderr: lines with ``-v``, a status line on a terminal.

The library logs each phase of its work with its time (``logging.getLogger(__name__)``
under the ``colift`` logger, level INFO) and never prints. :func:`progress` shows it:

* with ``-v/--verbose``: every record, one line each (``colift: paper none: …``);
* without it, when stderr is a terminal: one status line, redrawn in place with the
  seconds elapsed and the latest record, shown only once the command has run for
  :data:`SHOW_AFTER` seconds and erased when it ends (or before anything is printed);
* otherwise (a pipe, a file, the tests): warnings only, as before.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

__all__ = ["SHOW_AFTER", "progress"]

#: seconds before the status line appears: quick commands never show it
SHOW_AFTER = 1.0
#: seconds between redraws of the status line
REDRAW = 0.5

_FORMAT = "colift: %(message)s"


class _Lines(logging.Handler):
    """One line per record, on the stderr of the moment (pytest's capture included)."""

    def __init__(self, level: int) -> None:
        super().__init__(level)
        self.setFormatter(logging.Formatter(_FORMAT))

    def emit(self, record: logging.LogRecord) -> None:
        try:
            sys.stderr.write(self.format(record) + "\n")
            sys.stderr.flush()
        except Exception:  # as logging.StreamHandler: a broken stderr stops nothing
            self.handleError(record)


class _Status(logging.Handler):
    """The status line on a terminal: ``colift: 12 s  paper none: …``."""

    def __init__(self, stream: TextIO, clock: Any = time.monotonic) -> None:
        super().__init__(logging.INFO)
        self.setFormatter(logging.Formatter("%(message)s"))
        self.out, self.clock, self.start = stream, clock, clock()
        self.text, self.shown = "", False
        self.guard = threading.RLock()
        self.stop = threading.Event()

    def emit(self, record: logging.LogRecord) -> None:
        msg = self.format(record)
        with self.guard:
            if record.levelno >= logging.WARNING:  # a warning stays: its own line
                self.clear()
                self.out.write(f"colift: {msg}\n")
                self.out.flush()
            else:
                self.text = msg
                self.draw()

    def draw(self, force: bool = False) -> None:
        """Redraw the line, cut to the terminal's width (a wrapped line cannot be erased)."""
        with self.guard:
            elapsed = self.clock() - self.start
            if not self.text or (elapsed < SHOW_AFTER and not force):
                return
            width = _width(self.out) - 1
            line = f"colift: {elapsed:.0f} s  {self.text}"[: max(width, 10)]
            self.out.write(f"\r\x1b[K{line}")
            self.out.flush()
            self.shown = True

    def clear(self, forget: bool = False) -> None:
        """Erase the line; ``forget``: and show nothing until the next record (what
        was printed below it is newer)."""
        with self.guard:
            if forget:
                self.text = ""
            if self.shown:
                self.out.write("\r\x1b[K")
                self.out.flush()
                self.shown = False

    def tick(self) -> None:
        while not self.stop.wait(REDRAW):
            self.draw()


class _Clearing:
    """A stream (stdout) that erases the status line before anything is written to it."""

    def __init__(self, stream: TextIO, status: _Status) -> None:
        self._stream, self._status = stream, status

    def write(self, text: str) -> int:
        with self._status.guard:
            self._status.clear(forget=True)
            return self._stream.write(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _width(stream: Any) -> int:
    """The terminal's width in columns (80 where it cannot be asked)."""
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError):
        return 80


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


@contextmanager
def progress(verbose: bool) -> Iterator[None]:
    """Route the ``colift`` logger to stderr while a command runs (module docstring)."""
    logger = logging.getLogger("colift")
    saved = logger.level, logger.propagate
    status: _Status | None = None
    handler: logging.Handler
    if verbose or not _is_terminal(sys.stderr):
        handler = _Lines(logging.INFO if verbose else logging.WARNING)
    else:
        handler = status = _Status(sys.stderr)
    logger.addHandler(handler)
    logger.setLevel(logging.INFO if verbose or status is not None else logging.WARNING)
    logger.propagate = False  # not twice through the root logger's handler
    stdout, ticker = sys.stdout, None
    if status is not None:
        sys.stdout = _Clearing(stdout, status)  # type: ignore[assignment]
        ticker = threading.Thread(target=status.tick, name="colift-progress", daemon=True)
        ticker.start()
    try:
        yield
    finally:
        if status is not None and ticker is not None:
            status.stop.set()
            ticker.join()
            status.clear()
            sys.stdout = stdout
        logger.removeHandler(handler)
        logger.setLevel(saved[0])
        logger.propagate = saved[1]
