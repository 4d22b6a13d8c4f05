"""Issue 9 §3: output paths — links stay links, devices stay devices, refusals up front."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from colift.cli import main

PLAN = ["plan", "paper", "--grid", "31"]


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.fixture(scope="module")
def result31(tmp_path_factory):
    out = tmp_path_factory.mktemp("r31") / "r.json"
    assert main([*PLAN, "-o", str(out)]) == 0
    return out


def _chattr(flag: str, path: Path) -> None:
    try:
        r = subprocess.run(["chattr", flag, str(path)], capture_output=True)
    except FileNotFoundError:
        pytest.skip("chattr is not installed")
    if r.returncode != 0:
        pytest.skip(f"chattr {flag} not supported here: {r.stderr.decode().strip()}")


def test_symlink_target_is_written_and_the_link_stays(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to("real.json")
    assert main([*PLAN, "-o", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == "real.json"
    assert json.loads(real.read_text())["grid"] == 31
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "real.json"]


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.json"
    link.symlink_to("sub_target.json")
    assert main([*PLAN, "-o", str(link)]) == 0
    assert link.is_symlink() and json.loads((tmp_path / "sub_target.json").read_text())


def test_fifo_is_written_into_not_replaced(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    try:
        code = main([*PLAN, "-o", str(fifo)])
    finally:
        if reader.is_alive() and not got:  # unblock a reader if the write never came
            with open(fifo, "wb"):
                pass
        reader.join(timeout=30)
    assert code == 0
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert json.loads(got[0])["grid"] == 31
    assert [p.name for p in tmp_path.iterdir()] == ["pipe"]


def test_dev_null_stays_a_device(capsys):
    assert main([*PLAN, "-o", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize(
    "cmd",
    [
        [*PLAN, "-o", "/dev/full"],
        ["compare", "paper", "--grid", "31", "-o", "/dev/full"],
    ],
)
def test_dev_full_is_one_line_enospc_and_stays_a_device(capsys, cmd):
    before = os.stat("/dev/full")
    assert main(cmd) == 2
    line = _one_line_error(capsys)
    assert "/dev/full" in line and "No space left on device" in line
    after = os.stat("/dev/full")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_animate_and_simulate_to_dev_full(capsys, result31):
    assert main(["animate", str(result31), "--out", "/dev/full"]) == 2
    assert "No space left on device" in _one_line_error(capsys)
    assert main(["simulate", str(result31), "--time-scale", "1000", "-o", "/dev/full"]) == 2
    assert "No space left on device" in _one_line_error(capsys)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


#: every verb that writes one file, and what its work starts with (booby-trapped)
_WORK = {
    "plan": ("colift.cli.plan", "plan"),
    "compare": ("colift.cli.compare", "compare"),
    "report": ("colift.output.report", "build_report"),
    "simulate": ("colift.cli.simulate", "run_simulation"),
    "animate": ("colift.output.animate", "animation_gif"),
    "export": ("colift.output.export", "sample_plan"),
}


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("verb", sorted(_WORK))
def test_dev_full_is_refused_before_any_work(capsys, monkeypatch, result31, verb):
    """Issue 24 §6: /dev/full is writable by permission, yet every write fails; a
    zero-length write finds that out before the work (``report`` failed after 33 s)."""
    import importlib

    module, name = _WORK[verb]

    def no_work(*a, **k):
        raise AssertionError(f"{verb} did its work although its output cannot be written")

    monkeypatch.setattr(importlib.import_module(module), name, no_work)
    r = str(result31)
    cmd = {
        "plan": [*PLAN, "-o", "/dev/full"],
        "compare": ["compare", "paper", "--grid", "31", "-o", "/dev/full"],
        "report": ["report", "paper", "--grid", "31", "--out", "/dev/full"],
        "simulate": ["simulate", r, "-o", "/dev/full"],
        "animate": ["animate", r, "--out", "/dev/full"],
        "export": ["export", r, "--out", "/dev/full", "--format", "csv"],
    }[verb]
    assert main(cmd) == 2
    line = _one_line_error(capsys)
    assert "/dev/full" in line and "No space left on device" in line


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
def test_dev_stdout_onto_dev_full_is_refused_before_any_work(tmp_path, result31):
    # /dev/stdout is colift's own descriptor 1: the zero-length write goes there
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    with open("/dev/full", "wb") as full:
        r = subprocess.run(
            [sys.executable, "-m", "colift.cli", "export", str(result31), "--out", "/dev/stdout"]
            + ["--format", "csv"],
            stdout=full,
            stderr=subprocess.PIPE,
            cwd=tmp_path,
            env=env,
            timeout=300,
        )
    assert r.returncode == 2
    assert r.stderr.decode().strip() == (
        "colift: error: --out: cannot write '/dev/stdout': No space left on device"
    )


def test_dev_stdout_into_a_pipe(tmp_path):
    # a child process whose stdout is a pipe: the JSON arrives on the pipe
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    r = subprocess.run(
        [sys.executable, "-m", "colift.cli", *PLAN, "-o", "/dev/stdout"],
        capture_output=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    text = r.stdout.decode()
    start = text.index('{\n "colift_version"')
    doc, _ = json.JSONDecoder().raw_decode(text[start:])
    assert doc["grid"] == 31
    assert list(tmp_path.iterdir()) == []


def test_dev_stdout_in_process(capfd, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*PLAN, "-o", "/dev/stdout"]) == 0
    text = capfd.readouterr().out
    start = text.index('{\n "colift_version"')
    assert json.JSONDecoder().raw_decode(text[start:])[0]["grid"] == 31
    assert list(tmp_path.iterdir()) == []


def test_immutable_existing_file_is_refused_before_any_work(tmp_path, capsys, monkeypatch):
    target = tmp_path / "locked.json"
    target.write_text("keep me")
    _chattr("+i", target)
    import colift.cli.plan

    def no_planning(*a, **k):  # the refusal must come before planning
        raise AssertionError("planned although the output cannot be replaced")

    monkeypatch.setattr(colift.cli.plan, "plan", no_planning)
    try:
        assert main([*PLAN, "-o", str(target)]) == 2
        line = _one_line_error(capsys)
        assert "locked.json" in line and "immutable" in line
    finally:
        _chattr("-i", target)
    assert target.read_text() == "keep me"
    assert [p.name for p in tmp_path.iterdir()] == ["locked.json"]


def test_file_in_an_unwritable_directory_is_refused_up_front(tmp_path, capsys, monkeypatch):
    # as root, permission bits do not stop writes; an immutable directory does
    locked = tmp_path / "locked"
    locked.mkdir()
    _chattr("+i", locked)
    import colift.cli.plan
    import colift.cli.tradeoff

    monkeypatch.setattr(colift.cli.plan, "plan", lambda *a, **k: pytest.fail("planned"))
    monkeypatch.setattr(colift.cli.tradeoff, "tradeoff", lambda *a, **k: pytest.fail("computed"))
    try:
        for cmd, field in (
            ([*PLAN, "-o", str(locked / "r.json")], "--output"),
            (["report", "paper", "--grid", "31", "--out", str(locked / "r.html")], "--out"),
            (["tradeoff", "paper", "--grid", "31", "-o", str(locked / "t")], "--output"),
        ):
            assert main(cmd) == 2
            line = _one_line_error(capsys)
            assert field in line and "locked" in line and "Operation not permitted" in line
    finally:
        _chattr("-i", locked)
    assert list(locked.iterdir()) == []


def test_directory_where_no_file_can_be_created(capsys):
    # /proc exists and is a directory, but no file can be created in it (even as root)
    assert main([*PLAN, "-o", "/proc/colift-test.json"]) == 2
    line = _one_line_error(capsys)
    assert "/proc" in line and "cannot create a file" in line


def test_plot_into_unwritable_place_is_refused_before_reading(tmp_path, capsys, result31):
    (tmp_path / "afile").write_text("x")
    assert main(["plot", str(result31), "--out", str(tmp_path / "afile")]) == 2
    assert "not a directory" in _one_line_error(capsys)
    assert main(["plot", str(result31), "--out", "/proc/colift-figs"]) == 2
    assert "/proc" in _one_line_error(capsys)


def test_plot_writes_through_a_symlink_inside_the_directory(tmp_path, result31):
    out = tmp_path / "figs"
    out.mkdir()
    elsewhere = tmp_path / "elsewhere.png"
    (out / "mvc.png").symlink_to(elsewhere)
    assert main(["plot", str(result31), "--out", str(out)]) == 0
    assert (out / "mvc.png").is_symlink()
    assert elsewhere.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "cmd",
    [
        ["plan", "paper", "--grid", "31", "-o", ""],
        ["compare", "paper", "--grid", "31", "-o", ""],
        ["tradeoff", "paper", "--grid", "31", "-o", ""],
        ["report", "paper", "--grid", "31", "--out", ""],
    ],
)
def test_empty_output_path_is_an_error(tmp_path, capsys, monkeypatch, cmd):
    monkeypatch.chdir(tmp_path)
    assert main(cmd) == 2
    assert "empty" in _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_empty_output_for_readers(tmp_path, capsys, monkeypatch, result31):
    monkeypatch.chdir(tmp_path)
    for cmd in (
        ["simulate", str(result31), "-o", ""],
        ["animate", str(result31), "--out", ""],
        ["plot", str(result31), "--out", ""],
    ):
        assert main(cmd) == 2
        assert "empty" in _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_tradeoff_checks_the_json_too(tmp_path, capsys):
    (tmp_path / "t.json").mkdir()  # BASE.csv is writable, BASE.json is not
    assert main(["tradeoff", "paper", "--grid", "31", "-o", str(tmp_path / "t")]) == 2
    assert "t.json" in _one_line_error(capsys)
    assert not (tmp_path / "t.csv").exists()


def test_tradeoff_default_base_is_checked_before_work(tmp_path, capsys, monkeypatch):
    import colift.cli.tradeoff

    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper-tradeoff.csv").mkdir()
    monkeypatch.setattr(colift.cli.tradeoff, "tradeoff", lambda *a, **k: pytest.fail("computed"))
    assert main(["tradeoff", "paper", "--grid", "31"]) == 2
    assert "paper-tradeoff.csv" in _one_line_error(capsys)


@pytest.mark.parametrize("how", ["same", "link", "dotted"])
def test_an_output_that_is_the_commands_own_input_is_refused(tmp_path, capsys, how):
    """Issue 24 §2: `colift plan s.toml -o s.toml` replaced the scenario by the result,
    `colift export r.json --out r.json` the plan by a trajectory. Refused in one line
    (same device and inode: a symlink or another spelling of the path too), before any
    work, and the input is left as it was."""
    from colift import load_scenario
    from colift.scenario import scenario_to_toml

    sc = tmp_path / "s.toml"
    text = scenario_to_toml(load_scenario("paper").with_grid(21))
    sc.write_text(text)
    if how == "same":
        out = str(sc)
    elif how == "link":
        os.symlink(sc, tmp_path / "l.toml")
        out = str(tmp_path / "l.toml")
    else:
        out = str(tmp_path / "." / "s.toml")
    assert main(["plan", str(sc), "-o", out]) == 2
    err = capsys.readouterr().err.strip()
    assert "itself" in err and err.count("\n") == 0
    assert sc.read_text() == text


@pytest.mark.parametrize(
    "argv, said",
    [
        (["plan", "paper", "--grid", "41"], "traversal time"),
        (["compare", "paper", "--grid", "41"], "optimal"),
    ],
)
def test_data_on_stdout_is_the_whole_of_stdout(argv, said):
    """``-o /dev/stdout``: the JSON is all that stdout carries (``| jq`` works), and
    what the command says for the reader goes to stderr instead; a bug that leaves the
    summary on stdout makes stdout unreadable as JSON."""
    proc = subprocess.run(
        [sys.executable, "-m", "colift.cli", *argv, "-o", "/dev/stdout"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    json.loads(proc.stdout)
    assert said in proc.stderr
