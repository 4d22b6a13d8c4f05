"""Issue 9 §4: every command's numeric options, fuzzed. The CLI never prints a
traceback or a RuntimeWarning, exits 0, 1 or 2 (one line on stderr for 2), and leaves
behind only the files it was asked to write."""

from __future__ import annotations

import contextlib
import io
import os
import tempfile
import warnings
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from colift.cli import main

SPECIAL = [
    "0", "-0", "-1", "-1e300", "1e-300", "5e-324", "1e300", "1.8e308", "1e22",
    "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "", " ", "abc", "1,2", "0x10",
    "3", "31", "2", "3.5", "200002", "10000000", "1e20",
    "25", "20", "50", "60", "0.001", "75", "1e6", "1", "0.5", "1000", "1001",
]  # fmt: skip
#: a valid grid is kept small: the point is the parsing, not a long plan
NUMBERS = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**30), 10**30).filter(lambda n: not 32 <= n <= 200_001).map(str),
    st.text(max_size=4),
)


@pytest.fixture(scope="module")
def result31(tmp_path_factory):
    out = tmp_path_factory.mktemp("r31") / "r.json"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["plan", "paper", "--grid", "31", "-o", str(out)]) == 0
    return str(out)


def _fake_report(sc, fps=20.0):  # the report's own work is tested elsewhere; fast here
    return f"<html>{sc.name} {fps}</html>"


COMMANDS = {
    # name: (argv from two drawn values, files the command was asked to write)
    "plan": (lambda a, b, r: ["plan", "paper", f"--grid={a}", "-o", "p.json"], {"p.json"}),
    "compare": (lambda a, b, r: ["compare", "paper", f"--grid={a}", "-o", "c.json"], {"c.json"}),
    "tradeoff": (
        lambda a, b, r: ["tradeoff", "paper", f"--grid={a}", f"--internal-force={b}", "-o", "t"],
        {"t.csv", "t.json", "t.png", "t.svg"},  # the table and the figure
    ),
    "simulate": (lambda a, b, r: ["simulate", r, f"--time-scale={a}", "-o", "s.json"], {"s.json"}),
    "animate": (lambda a, b, r: ["animate", r, f"--fps={a}", "--out", "m.gif"], {"m.gif"}),
    "report": (
        lambda a, b, r: ["report", "paper", f"--grid={a}", f"--fps={b}", "--out", "r.html"],
        {"r.html"},
    ),
}


def _run(argv: list[str]) -> tuple[int, str, list[warnings.WarningMessage], set[str]]:
    old = os.getcwd()
    with tempfile.TemporaryDirectory() as d:
        os.chdir(d)
        try:
            out, err = io.StringIO(), io.StringIO()
            with (
                warnings.catch_warnings(record=True) as caught,
                contextlib.redirect_stdout(out),
                contextlib.redirect_stderr(err),
                mock.patch("colift.output.report.build_report", _fake_report),
            ):
                warnings.simplefilter("always")
                code = main(argv)
            files = {p.name for p in Path(d).iterdir()}
        finally:
            os.chdir(old)
    return code, err.getvalue(), caught, files


@pytest.mark.parametrize("command", sorted(COMMANDS))
@given(a=NUMBERS, b=NUMBERS)
# valid values too, so that commands which do real work are checked doing it:
# grid 31 / time-scale 31 / report fps 20; grid 25, fps 25; time-scale 0.5
@example(a="31", b="20")
@example(a="25", b="inf")
@example(a="0.5", b="50")
@settings(max_examples=7, deadline=None)
def test_numeric_options_never_crash_or_litter(result31, command, a, b):
    make, allowed = COMMANDS[command]
    code, err, caught, files = _run(make(a, b, result31))
    assert code in (0, 1, 2)
    assert "Traceback" not in err
    runtime = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    assert not runtime, [str(w.message) for w in runtime]
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
        assert files == set(), files  # refused: nothing written at all
    else:
        assert files <= allowed, files
