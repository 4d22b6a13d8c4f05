"""Hardening (#24): deep nesting, and messages that mislead or overflow."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from colift.cli import main


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


@pytest.mark.parametrize(
    "text",
    ["[" * 200000, "a = " + "[" * 100000 + "]" * 100000 + "\n"],
    ids=["tables", "arrays"],
)
def test_a_deeply_nested_toml_is_one_line(tmp_path, capsys, text):
    f = tmp_path / "deep.toml"
    f.write_text(text)
    assert main(["plan", str(f), "-o", str(tmp_path / "r.json")]) == 2
    line = _one_line(capsys)
    assert "deep.toml" in line and ("nested too deeply" in line or "not valid TOML" in line)
    assert not (tmp_path / "r.json").exists()


def test_any_recursion_error_is_one_line(monkeypatch, capsys):
    from colift.cli import scenario as verb

    def boom(args):
        raise RecursionError("maximum recursion depth exceeded")

    monkeypatch.setattr(verb, "run", boom)
    assert main(["scenario", "show", "paper"]) == 2
    assert "nested too deeply" in _one_line(capsys)


def test_a_utf8_bom_is_accepted(tmp_path, capsys):
    from colift import load_scenario
    from colift.scenario import scenario_to_toml

    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + scenario_to_toml(load_scenario("paper")).encode())
    assert load_scenario(f).robots == load_scenario("paper").robots


def _ur5(**changes):
    """The ur5-pair scenario as a dict, with ``changes`` (dotted keys) applied."""
    import tomllib
    from importlib import resources

    text = resources.files("colift.scenarios").joinpath("ur5-pair.toml").read_text()
    d = tomllib.loads(text)
    for key, value in changes.items():
        *head, last = key.split(".")
        node = d
        for part in head:
            node = node[int(part)] if part.isdigit() else node[part]
        node[int(last) if last.isdigit() else last] = value
    return d


def _message(d) -> str:
    from colift import ColiftError, scenario_from_dict

    with pytest.raises(ColiftError) as exc:
        scenario_from_dict(d)
    return str(exc.value)


def test_no_numpy_repr_in_messages():
    """A path that does not move quoted its pose as ``(np.float64(0.55), ...)``."""
    wp = {"xyz": [0.55, 0.0, 0.12], "rpy": [0.0, 0.0, 0.0]}
    msg = _message(_ur5(**{"path.waypoints": [wp, dict(wp)]}))
    assert "same pose" in msg and "np." not in msg and "[0.55, 0.0, 0.12]" in msg


def test_given_shows_plain_numbers_and_cuts_long_values():
    import numpy as np

    from colift.fields import MAX_SHOWN, given

    assert given(np.float64(0.0)) == "0.0"
    assert given((np.float64(1.5), 2)) == "[1.5, 2]"
    text = given(list(range(100000)))
    assert len(text) < MAX_SHOWN + 60 and "100000 values" in text


def test_a_huge_q_init_is_not_echoed_whole(tmp_path, capsys):
    """A 100,000-element q_init was quoted whole: a 500 KB line."""
    from colift.scenario import scenario_to_toml  # noqa: F401

    f = tmp_path / "huge.toml"
    text = (Path(__file__).parent / "data" / "ur5-demo.toml").read_text()
    old = "q_init = [-0.16, -1.25, 2.07, -2.40, -1.57, -1.23]"
    assert old in text
    f.write_text(text.replace(old, "q_init = [" + ", ".join(["0.1"] * 100000) + "]", 1))
    assert main(["plan", str(f), "--grid", "11", "-o", str(tmp_path / "r.json")]) == 2
    line = _one_line(capsys)
    assert "q_init" in line and len(line) < 500 and "100000 values" in line


def test_nan_in_a_3x3_inertia_says_finite():
    nan = float("nan")
    msg = _message(_ur5(**{"object.inertia": [[nan, 0, 0], [0, 1, 0], [0, 0, 1]]}))
    assert "object.inertia" in msg and "finite" in msg and "3×3" not in msg


def test_mixing_kinds_names_the_first_robot_of_another_kind():
    """[planar, spatial, spatial] blamed robots[0], the planar one, for the mix."""
    import tomllib

    from colift import ColiftError, load_scenario, scenario_from_dict
    from colift.scenario import scenario_to_toml

    planar = tomllib.loads(scenario_to_toml(load_scenario("paper")))
    spatial = _ur5()
    d = dict(planar, robots=[planar["robots"][0], *spatial["robots"]])
    with pytest.raises(ColiftError, match=r"^robots\[1\]: a spatial robot, but robots\[0\] is"):
        scenario_from_dict(d)


def test_export_to_a_directory_says_it_is_one(tmp_path, capsys):
    """``--out DIR`` said it must end in .csv, .npz or .json."""
    doc = tmp_path / "r.json"
    assert main(["plan", "paper", "--grid", "11", "-o", str(doc)]) == 0
    capsys.readouterr()
    for extra in ([], ["--format", "csv"]):
        assert main(["export", str(doc), "--out", str(tmp_path), *extra]) == 2
        assert "is a directory" in _one_line(capsys)


@pytest.mark.parametrize("name", ["x.csv", "x.npz", "x.JSONL"])
def test_plan_refuses_an_output_that_is_not_json(tmp_path, capsys, name):
    """``plan -o x.csv`` wrote JSON into a .csv."""
    out = tmp_path / name
    assert main(["plan", "paper", "--grid", "11", "-o", str(out)]) == 2
    line = _one_line(capsys)
    assert line.startswith("colift: error: --output") and ".json" in line
    assert not out.exists()


def test_plan_output_json_or_no_suffix_is_accepted(tmp_path, capsys):
    for name in ("x.json", "X.JSON", "plain"):
        assert main(["plan", "paper", "--grid", "11", "-o", str(tmp_path / name)]) == 0
        assert (tmp_path / name).exists()


def _row(strategy, T, speedup, **kw):
    from colift.planning.analysis import CompareRow

    base = dict(
        strategy=strategy,
        status="ok",
        traversal_time=T,
        speedup=speedup,
        mvc_area=1.0,
        mean_abs_e=0.0,
        peak_mvc_use=100.0,
        peak_internal_force=0.0,
        peak_internal_moment=0.0,
        peak_torque_use=100.0,
        compute_time=0.1,
        message="",
    )
    return CompareRow(**{**base, **kw})


def test_compare_calls_equal_times_equal(capsys):
    """0.334774 s was SLOWER than 0.334774 s (a 1e-12 round-off)."""
    from colift.cli.compare import _print_notes
    from colift.scenario import load_scenario

    T = 0.334774
    rows = [_row("none", T, 1.0), _row("optimal", T * (1 + 1e-12), 1 / (1 + 1e-12))]
    _print_notes(load_scenario("paper"), rows)
    out = capsys.readouterr().out
    assert "SLOWER" not in out and "equal within 0.01 %" in out
    rows = [_row("none", T, 1.0), _row("optimal", T * 1.01, 1 / 1.01)]
    _print_notes(load_scenario("paper"), rows)
    assert "'optimal' is SLOWER" in capsys.readouterr().out


def test_compare_does_not_show_peaks_it_never_computed(capsys):
    """A failed plan's peaks were zeros, as if measured."""
    from conftest import variant

    from colift.cli.compare import _print_table
    from colift.planning.analysis import compare_row
    from colift.planning.plan import plan
    from colift.scenario import scenario_from_dict

    res = plan(scenario_from_dict(variant(**{"planner.start_speed": 50.0})).with_grid(51), "none")
    assert res.status != "ok"
    row = compare_row(res, None, 0.1)
    assert (row.peak_mvc_use, row.peak_internal_force, row.peak_torque_use) == (None,) * 3
    _print_table([row])
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert " 0.0 " not in line and " - " in line


DEMO = (Path(__file__).parent / "data" / "ur5-demo.toml").read_text()


def _plan_demo(tmp_path, capsys, old, new, grid="11"):
    assert old in DEMO, old
    f = tmp_path / "t.toml"
    f.write_text(DEMO.replace(old, new, 1))
    out = tmp_path / "t.json"
    assert main(["plan", str(f), "--grid", grid, "-o", str(out)]) == 2
    assert not out.exists()
    return _one_line(capsys)


@pytest.mark.parametrize(
    ("frame", "says"),
    [
        ("base_link", "no joint moves frame 'base_link'"),
        ("shoulder_link", "frame 'shoulder_link' is not moved by shoulder_lift_joint"),
    ],
)
def test_a_tool_frame_no_joint_moves_is_a_model_error(tmp_path, capsys, frame, says):
    """It was "the IK does not reach the grasp pose ... (pose out of reach ...)"."""
    line = _plan_demo(tmp_path, capsys, 'tool_frame = "tool0"', f'tool_frame = "{frame}"')
    assert "robots['left'].tool_frame: " in line and says in line


def test_a_pose_near_the_base_is_not_called_out_of_reach(tmp_path, capsys):
    """0.141 m from the base of a UR5 was "pose out of reach"."""
    old = "base = { xyz = [0.12, -0.62, 0.0]"
    line = _plan_demo(tmp_path, capsys, old, "base = { xyz = [0.5, -0.3, 0.0]")
    assert "robot 'left' at s=0" in line and "residual" in line
    assert "out of reach" not in line and "within the links' total length" in line
    assert "σ_min(J) = " in line and "seeds around q_init" in line and "colift ik" in line


def test_the_ik_failing_near_a_singular_pose_says_so(tmp_path, capsys):
    """Lifting the panel until the arm stretches out: the continuation fails at the edge
    of the workspace, a singular pose, which the message never said."""
    old = "{ xyz = [0.50, 0.02, 0.32]"
    line = _plan_demo(tmp_path, capsys, old, "{ xyz = [0.50, 0.02, 0.9]", grid="51")
    assert "robot 'left' at s=0.8" in line and "residual" in line
    assert "near a singular pose: σ_min(J) = " in line and "the last point reached" in line


def test_a_pose_beyond_the_links_length_is_out_of_reach(tmp_path, capsys):
    old = "base = { xyz = [0.12, -0.62, 0.0]"
    line = _plan_demo(tmp_path, capsys, old, "base = { xyz = [0.12, -1.62, 0.0]")
    assert "beyond the links' total length" in line and "the pose is out of reach" in line


def test_a_seed_near_q_init_is_offered_where_one_reaches_the_pose():
    import tomllib

    from colift.robots.spatial.ik import IK_TOL, _seed_hint, solve_ik
    from colift.scenario import load_scenario

    arm = load_scenario("ur5-pair").robots[0].arm(9.81)
    data = arm.model.createData()
    q_far = arm.q_init + np.array([0.3, -0.2, 0.2, 0.1, 0.3, -0.2])
    pin.framesForwardKinematics(arm.model, data, q_far)
    target = pin.SE3(data.oMf[arm.tool_frame_id])
    hint = _seed_hint(arm, target)
    assert hint.startswith("; a seed near q_init reaches it: q_init = [")
    q = np.array(tomllib.loads(hint.split(": ", 1)[1])["q_init"])
    assert solve_ik(arm, arm.model.createData(), target, q)[2] < IK_TOL


def test_colift_ik_prints_a_q_init_line_per_robot(tmp_path, capsys):
    import tomllib

    from colift import load_scenario

    f = tmp_path / "demo.toml"
    f.write_text(DEMO)
    assert main(["ik", str(f), "--s", "0"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("# colift ik: scenario 'ur5-demo' at s=0")
    sc = load_scenario(f)
    assert len(lines) == 1 + len(sc.robots)
    for line, rob in zip(lines[1:], sc.robots, strict=True):
        assert line.startswith("q_init = [") and line.endswith(f"  # {rob.name}")
        q = np.array(tomllib.loads(line)["q_init"])
        # the IK solution from q_init: near it, and the pose it reaches is the grasp's
        assert q.shape == (6,) and np.abs(q - np.array(rob.q_init)).max() < 0.05
    # pasted back, the lines change nothing a plan sees at s = 0
    text = DEMO
    for line, rob in zip(lines[1:], sc.robots, strict=True):
        text = text.replace(_q_init_line(DEMO, rob.name), line.split("  #")[0])
    f.write_text(text)
    assert main(["ik", str(f)]) == 0
    again = capsys.readouterr().out.strip().splitlines()
    for a, b in zip(again[1:], lines[1:], strict=True):
        qa, qb = (np.array(tomllib.loads(x)["q_init"]) for x in (a, b))
        assert np.abs(qa - qb).max() <= 2e-6


def _q_init_line(text: str, name: str) -> str:
    """The ``q_init = ...`` line of robot ``name`` in a scenario's text."""
    block = text[text.index(f'name = "{name}"') :]
    return next(ln for ln in block.splitlines() if ln.startswith("q_init = "))


@pytest.mark.parametrize("value", ["-0.1", "1.5", "nan", "x"])
def test_colift_ik_refuses_an_s_outside_the_path(capsys, value):
    assert main(["ik", "ur5-pair", "--s", value]) == 2
    line = _one_line(capsys)
    assert "--s" in line and "[0, 1]" in line
