"""Regressions from a hostile test of the new features (names, bounds, messages)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import variant

from colift import ColiftError, load_scenario, plan, scenario_from_dict
from colift.cli import main
from colift.results.document import result_to_dict, write_json
from colift.scenario import scenario_to_toml


@pytest.mark.parametrize("name", ["a&amp;b", 'a"b', "a\nb", "has,comma", "", "1abc", "x" * 65])
def test_robot_names_must_be_identifiers(name):
    """Names become MuJoCo element names, CSV columns and TOML strings: a '&', a quote, a
    newline or a comma broke simulate, scenario show and export."""
    d = variant(**{"robots[0].name": name})
    with pytest.raises(ColiftError, match=r"robots\[0\]\.name"):
        scenario_from_dict(d)


def test_valid_names_still_pass():
    sc = scenario_from_dict(variant(**{"robots[0].name": "arm_A-1"}))
    assert sc.robots[0].name == "arm_A-1"


@pytest.mark.parametrize("field", ["velocity_limits", "acceleration_limits"])
def test_rate_limits_are_capped(field):
    d = variant(**{f"robots[0].{field}": [1e300, 1.0, 1.0]})
    with pytest.raises(ColiftError, match=rf"robots\[0\]\.{field}\[0\]: must be at most 1e\+06"):
        scenario_from_dict(d)


def test_a_binary_result_file_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bin.json"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    assert main(["export", str(bad), "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "UTF-8" in err[0]


@pytest.fixture(scope="module")
def small_doc(tmp_path_factory):
    path = tmp_path_factory.mktemp("r") / "r.json"
    write_json(path, result_to_dict(plan(load_scenario("paper").with_grid(31), "none")))
    return path


def test_animate_refuses_too_many_frames_and_non_gif_names(small_doc, tmp_path, capsys):
    out = tmp_path / "m.gif"
    assert main(["animate", str(small_doc), "--out", str(out), "--slow", "1e6"]) == 2
    assert "frames" in capsys.readouterr().err and not out.exists()
    png = tmp_path / "m.png"
    assert main(["animate", str(small_doc), "--out", str(png)]) == 2
    assert ".gif" in capsys.readouterr().err and not png.exists()


def test_insertion_never_grows_the_grid_beyond_its_cap():
    sc = (
        load_scenario("stretch")
        .with_grid(101)
        .with_planner(refine_method="insert", tolerance=0.0, max_refinements=20)
    )
    res = plan(sc, "optimal")
    cc = res.continuous_check
    assert cc.grid_final <= 4 * cc.grid_initial
    if not cc.passed:
        assert "beyond 4x" in res.message or "refinement cap" in res.message


def test_limits_exceeded_results_keep_their_peak_uses(tmp_path):
    res = plan(load_scenario("stretch").with_grid(101), "optimal", refine=False)
    assert res.status == "limits_exceeded"
    doc = json.loads(json.dumps(result_to_dict(res)))
    peak = max(max(v) for v in doc["peak_torque_use"].values())
    # the node torques of this plan reach their limits (TOPP binds), so not zero
    assert peak == pytest.approx(np.abs(res.torque_use()).max()) and peak > 0.99
    assert doc["binding_joints"]


def test_compare_names_the_strategy_it_did_not_run(capsys):
    assert main(["compare", "trio", "--grid", "31"]) == 0
    out = capsys.readouterr().out
    assert "'fuzzy' not run" in out and "3 robots" in out


def test_plan_simulate_that_cannot_run_exits_1_not_2(tmp_path, capsys):
    """A plan too slow to simulate within the bound: the plan is made and written; that
    the replay is refused is a failure of the run (1), not bad input (2)."""
    d = variant(**{"grid.points": 31})
    for r in d["robots"]:
        r["velocity_limits"] = [1e-3, 1e-3, 1e-3]  # T of hundreds of seconds
    p = tmp_path / "slow.toml"
    p.write_text(scenario_to_toml(scenario_from_dict(d)))
    out = tmp_path / "r.json"
    code = main(["plan", str(p), "--simulate", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 1 and "cannot be simulated" in err and out.is_file()


def _edited(path, tmp_path, edit):
    doc = json.loads(path.read_text())
    edit(doc)
    out = tmp_path / "edited.json"
    out.write_text(json.dumps(doc))
    return out


@pytest.mark.parametrize(
    "edit, needle",
    [
        # the profile scaled by hand: t no longer follows from s and sdot
        (lambda d: d.__setitem__("sdot", [v * 100 for v in d["sdot"]]), "result.t"),
        # a heavier panel in the embedded scenario: the torques no longer follow
        (
            lambda d: d.__setitem__(
                "scenario_toml", d["scenario_toml"].replace("mass = 20.0", "mass = 90.0")
            ),
            "result.torques",
        ),
        # a failed continuous check with its status set to ok
        (
            lambda d: d["continuous_check"].__setitem__("passed", False),
            "continuous_check",
        ),
    ],
)
def test_edited_result_files_are_not_exported_or_replayed(
    small_doc, tmp_path, capsys, edit, needle
):
    bad = _edited(small_doc, tmp_path, edit)
    for cmd in (
        ["export", str(bad), "--out", str(tmp_path / "x.csv")],
        ["simulate", str(bad)],
    ):
        assert main(cmd) == 2, cmd
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and needle in err[0], err
    assert not (tmp_path / "x.csv").exists()
    # the unedited file is accepted by both
    assert main(["export", str(small_doc), "--out", str(tmp_path / "ok.csv")]) == 0


def test_a_limits_exceeded_result_edited_to_ok_is_refused(tmp_path, capsys):
    """status, passed and max_ratio all edited to say ok: the check, run again on the
    file's own motion, finds the excess (curve optimal at 11 points: 1.41 of a limit)."""
    out = tmp_path / "le.json"
    assert (
        main(
            [
                "plan",
                "curve",
                "--grid",
                "11",
                "--strategy",
                "optimal",
                "--no-refine",
                "-o",
                str(out),
            ]
        )
        == 1
    )

    def lie(d):
        d["status"] = "ok"
        d["continuous_check"].update(passed=True, max_ratio=0.99)

    bad = _edited(out, tmp_path, lie)
    capsys.readouterr()
    assert main(["export", str(bad), "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "result.continuous_check" in err[0] and "1.41" in err[0], err
    assert not (tmp_path / "x.csv").exists()
