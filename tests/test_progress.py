"""Issue 24 §7: ``-v`` logs every phase with its time; a terminal gets a status line;
a pipe or a file gets nothing (the library never prints)."""

from __future__ import annotations

import io
import logging
import os
import re
import subprocess
import sys

import pytest

import colift.cli._progress as progress
from colift.cli import main

PLAN51 = ["plan", "paper", "--grid", "51"]


def _colift(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run(
        [sys.executable, "-m", "colift.cli", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


def test_verbose_logs_the_phases_of_a_plan_with_their_times():
    r = _colift("-v", *PLAN51)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    assert lines and all(line.startswith("colift: paper none: ") for line in lines), lines
    phases = [
        r"planning on 51 points$",
        r"kinematics and dynamics on 51 points, \d+\.\d\d s$",
        r"51 points: strategy \d+\.\d\d s, MVC \d+\.\d\d s, TOPP-RA \d+\.\d\d s, "
        r"evaluation \d+\.\d\d s: ok$",
        r"continuous-time check of 50 intervals: worst [0-9.]+ of a limit, \d+\.\d\d s$",
        r"ok, T = 0\.7\d+ s, \d+\.\d\d s in all$",
    ]
    for phase in phases:
        assert any(re.search(phase, line) for line in lines), (phase, lines)
    assert re.search(r"ok, T = ", lines[-1])  # the last line is the plan's end
    assert r.stdout.startswith("paper: panel")  # the summary is unchanged, on stdout


def test_without_verbose_stderr_is_empty():
    r = _colift(*PLAN51)
    assert r.returncode == 0
    assert r.stderr == ""
    assert "traversal time" in r.stdout


def test_verbose_in_process_and_the_logger_is_restored(capsys):
    logger = logging.getLogger("colift")
    before = (logger.level, logger.propagate, list(logger.handlers))
    assert main(["-v", *PLAN51]) == 0
    err = capsys.readouterr().err
    assert "colift: paper none: ok, T = " in err
    assert (logger.level, logger.propagate, list(logger.handlers)) == before
    assert main(PLAN51) == 0
    assert capsys.readouterr().err == ""


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_a_terminal_gets_a_status_line_that_is_erased(monkeypatch, capsys):
    tty = _Terminal()
    monkeypatch.setattr(sys, "stderr", tty)
    monkeypatch.setattr(progress, "SHOW_AFTER", 0.0)
    assert main(PLAN51) == 0
    err = tty.getvalue()
    assert "\r\x1b[Kcolift: " in err and "paper none: " in err
    assert "\n" not in err  # only the status line, redrawn in place
    assert err.endswith("\r\x1b[K")  # and erased at the end
    out = capsys.readouterr().out
    assert out.startswith("paper: panel") and "\x1b" not in out


def test_status_line_waits_is_cut_and_leaves_warnings_as_lines():
    now = [0.0]
    tty = _Terminal()
    st = progress._Status(tty, clock=lambda: now[0])

    def record(level: int, msg: str) -> logging.LogRecord:
        return logging.LogRecord("colift.x", level, __file__, 1, msg, None, None)

    st.emit(record(logging.INFO, "quick"))
    assert tty.getvalue() == ""  # under SHOW_AFTER: nothing shown
    now[0] = 12.0
    st.emit(record(logging.INFO, "x" * 500))
    line = tty.getvalue().split("\r\x1b[K")[-1]
    assert line.startswith("colift: 12 s  xxx") and len(line) < 100
    st.emit(record(logging.WARNING, "a warning"))
    assert tty.getvalue().endswith("\r\x1b[Kcolift: a warning\n")
    out = progress._Clearing(io.StringIO(), st)
    st.draw()  # the latest INFO text is the long one: shown again
    assert st.shown
    out.write("summary\n")  # stdout erases the line and it stays erased
    assert not st.shown and tty.getvalue().endswith("\r\x1b[K")
    st.draw()
    assert not st.shown


@pytest.mark.parametrize("verbose", [False, True])
def test_progress_on_a_pipe_writes_no_status(monkeypatch, verbose):
    pipe = io.StringIO()  # isatty() is False
    monkeypatch.setattr(sys, "stderr", pipe)
    with progress.progress(verbose):
        logging.getLogger("colift.planning.plan").info("a phase")
        logging.getLogger("colift.planning.plan").warning("a warning")
    expected = ("colift: a phase\n" if verbose else "") + "colift: a warning\n"
    assert pipe.getvalue() == expected
