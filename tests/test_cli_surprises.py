"""Issue 9 §4: remaining tracebacks and silent surprises, each a one-line error or a
documented behaviour."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from conftest import variant

from colift import ColiftError, ScenarioError, scenario_from_dict
from colift.cli import main
from colift.output.animate import GIF_FPS, animation_gif, check_fps
from colift.scenario import embedded_names, scenario_to_toml


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.fixture(scope="module")
def result31(tmp_path_factory):
    out = tmp_path_factory.mktemp("r31") / "r.json"
    assert main(["plan", "paper", "--grid", "31", "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def infeasible(tmp_path_factory):
    d = tmp_path_factory.mktemp("inf")
    src = d / "fast.toml"
    src.write_text(scenario_to_toml(scenario_from_dict(variant(**{"planner.start_speed": 50.0}))))
    out = d / "r.json"
    assert main(["plan", str(src), "--grid", "31", "-o", str(out)]) == 1
    return out


# ---------------------------------------------------------------- fps


def test_gif_frame_rates_are_those_with_a_whole_delay_of_2_to_100_hundredths():
    # independent: fps = 100/k for whole k in 2..100 that give a whole-number fps
    expected = sorted(100 / k for k in range(2, 101) if (100 / k).is_integer())
    assert sorted(GIF_FPS) == expected == [1, 2, 4, 5, 10, 20, 25, 50]
    for fps in expected:
        assert check_fps(fps) == fps and isinstance(check_fps(int(fps)), float)


@pytest.mark.parametrize(
    "fps", [0.001, 1e-300, 0, -25, 60, 75, 100, 300, 1e6, 24.9, float("nan"), float("inf"), True]
)
def test_check_fps_refuses_what_a_gif_cannot_show(fps):
    with pytest.raises(ColiftError, match=r"^fps: must be one of 1, 2, 4, 5, 10, 20, 25, 50"):
        check_fps(fps)


@pytest.mark.parametrize("fps", ["0.001", "1e-300", "60", "75", "300", "1e6", "nan", "x"])
def test_animate_and_report_refuse_bad_fps_before_work(tmp_path, capsys, result31, fps):
    gif, page = tmp_path / "m.gif", tmp_path / "r.html"
    assert main(["animate", str(result31), "--out", str(gif), "--fps", fps]) == 2
    assert "fps" in (line := _one_line_error(capsys)) and fps in line
    assert main(["report", "paper", "--grid", "31", "--out", str(page), "--fps", fps]) == 2
    assert "fps" in _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


def test_gif_plays_at_the_requested_fps(result31):
    from io import BytesIO

    from PIL import Image

    doc = json.loads(result31.read_text())
    im = Image.open(BytesIO(animation_gif(doc, fps=50, slow=1)))
    assert im.info["duration"] == 20  # 1/50 s exactly, in milliseconds
    # one frame per 0.02 s of motion, then the hold: its frames show the same pose at T,
    # and the GIF merges them into one frame lasting the whole 0.5 s
    T = doc["traversal_time"]
    n_motion = int(np.count_nonzero(np.arange(0.0, T + 0.5 + 1e-12, 0.02) < T))
    assert im.n_frames == n_motion + 1
    im.seek(im.n_frames - 1)
    assert im.info["duration"] >= 500 - 20


# ---------------------------------------------------------------- paths that do not move


def test_line_path_that_does_not_move_is_refused(tmp_path, capsys):
    d = variant(**{"path.end": [1.2, 1.2, 0.0]})  # = path.start
    with pytest.raises(ScenarioError, match=r"^path: start and end are the same pose"):
        scenario_from_dict(d)
    src = tmp_path / "still.toml"
    text = scenario_to_toml(scenario_from_dict(variant()))
    src.write_text(text.replace("end = [1.2, 2.2, 0.7853981633974483]", "end = [1.2, 1.2, 0.0]"))
    out = tmp_path / "r.json"
    assert main(["plan", str(src), "-o", str(out)]) == 2
    assert "path: start and end are the same pose [1.2, 1.2, 0.0]" in _one_line_error(capsys)
    assert not out.exists()


def test_spline_whose_waypoints_are_all_equal_is_refused():
    d = variant()
    d["path"] = {"kind": "spline", "waypoints": [[1.2, 1.2, 0.0]] * 3}
    with pytest.raises(ScenarioError, match=r"^path: all waypoints are the same pose"):
        scenario_from_dict(d)
    d["path"]["waypoints"] = [[1.2, 1.2, 0.0], [1.2, 1.2, 0.0], [1.2, 1.6, 0.3]]
    assert scenario_from_dict(d).path.kind == "spline"  # a repeated waypoint still moves


def test_path_moving_only_in_angle_is_a_path():
    d = variant(**{"path.end": [1.2, 1.2, 0.3]})
    assert scenario_from_dict(d).path.waypoints[1] == (1.2, 1.2, 0.3)


# ---------------------------------------------------------------- reachability digits


def test_unreachable_message_cannot_contradict_itself(tmp_path, capsys):
    # left: base (0, 0), L1 + L2 = 3 m, L3 = 0.25 m, grasp 0.5 m left of the panel COM
    # with θ = 0: a COM at (3.7504, 0) puts the wrist at 3.7504 − 0.5 − 0.25 = 3.0004 m
    d = variant(**{"path.start": [3.7504, 0.0, 0.0], "path.end": [3.7504, 0.5, 0.0]})
    src = tmp_path / "far.toml"
    src.write_text(scenario_to_toml(scenario_from_dict(d)))
    assert main(["plan", str(src), "--grid", "31"]) == 2
    line = _one_line_error(capsys)
    m = re.search(r"distance (\S+) m .* annulus \[(\S+), (\S+)\] m", line)
    assert m, line
    dist, lo, hi = (float(v) for v in m.groups())
    assert not lo <= dist <= hi
    assert dist == pytest.approx(3.0004, abs=1e-9) and hi == 3.0 and lo == pytest.approx(0.2)


# ---------------------------------------------------------------- options silently ignored


def test_feedback_without_simulate_is_an_error(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["plan", "paper", "--grid", "31", "--feedback", "pd", "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "--feedback pd" in line and "--simulate" in line
    assert not out.exists()


def test_feedback_with_simulate_is_used(capsys):
    assert main(["plan", "paper", "--grid", "31", "--simulate", "--feedback", "pd"]) in (0, 1)
    assert "feedback 'pd'" in capsys.readouterr().out


# ---------------------------------------------------------------- infeasible results


def test_plot_refuses_an_infeasible_result_like_animate_and_simulate(tmp_path, capsys, infeasible):
    figs = tmp_path / "figs"
    for cmd in (
        ["plot", str(infeasible), "--out", str(figs)],
        ["animate", str(infeasible), "--out", str(tmp_path / "m.gif")],
        ["simulate", str(infeasible)],
    ):
        assert main(cmd) == 2
        assert "result.status" in (line := _one_line_error(capsys)) and "infeasible" in line
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- --help


def test_help_says_what_colift_does_in_plain_words(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for markup in ("``", ":class:", ":func:", "main(argv)"):
        assert markup not in out
    assert "robot arms" in out and "panel" in out and "MuJoCo" in out
    names = embedded_names()
    assert names and all(n in out for n in names)


def test_a_closed_pipe_ends_quietly():
    """`colift … | true`: the reader is gone before colift writes; no BrokenPipeError
    traceback or "Exception ignored" message, exit 141 (128 + SIGPIPE) as Unix tools."""
    import subprocess
    import sys

    cmd = f"{sys.executable} -m colift.cli scenario show paper | true"
    proc = subprocess.run(
        ["bash", "-c", f"{cmd}; echo ${{PIPESTATUS[0]}}"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert "Traceback" not in proc.stderr and "BrokenPipe" not in proc.stderr, proc.stderr
    assert proc.stdout.strip() in ("141", "0")  # 0 only if colift wrote before `true` ended
