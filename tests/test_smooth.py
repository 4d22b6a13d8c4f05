"""Smooth plans (issue 20): joint jerk and torque-rate limits, ``s̈ = 0`` at both ends.

Schema and bad input here; the jerk along the path, the check and the planner below.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from conftest import variant

from colift import ColiftError, load_scenario, scenario_from_dict
from colift.cli import main
from colift.scenario import scenario_to_toml

JERK = (400.0, 400.0, 400.0)
RATE = (4000.0, 4000.0, 4000.0)


def with_smooth(sc, jerk=JERK, rate=RATE, **planner):
    rob = tuple(
        dataclasses.replace(r, jerk_limits=jerk, torque_rate_limits=rate) for r in sc.robots
    )
    sc = dataclasses.replace(sc, robots=rob)
    return sc.with_planner(**planner) if planner else sc


@pytest.mark.parametrize(
    "field, value, needle",
    [
        ("jerk_limits", [3.0, -1.0, 3.0], "robots[0].jerk_limits[1]"),
        ("jerk_limits", [3.0, 3.0], "robots[0].jerk_limits"),
        ("torque_rate_limits", [3.0, float("nan"), 3.0], "robots[0].torque_rate_limits[1]"),
        ("torque_rate_limits", "fast", "robots[0].torque_rate_limits"),
    ],
)
def test_bad_smooth_limits_name_robot_and_field(tmp_path, capsys, field, value, needle):
    d = variant()
    d["robots"][0][field] = value
    with pytest.raises(ColiftError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        scenario_from_dict(d)
    text = scenario_to_toml(scenario_from_dict(variant()))
    if isinstance(value, list):
        val = "[" + ", ".join("nan" if v != v else repr(float(v)) for v in value) + "]"
    else:
        val = f'"{value}"'
    text = text.replace("[[robots]]\n", f"[[robots]]\n{field} = {val}\n", 1)
    p = tmp_path / "bad.toml"
    p.write_text(text)
    out = tmp_path / "o.json"
    assert main(["plan", str(p), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and not out.exists()


def test_bad_smooth_ends_names_the_field():
    d = variant()
    d.setdefault("planner", {})["smooth_ends"] = "yes"
    with pytest.raises(ColiftError, match=r"planner\.smooth_ends.*'yes'"):
        scenario_from_dict(d)


def test_smooth_fields_round_trip_through_toml(tmp_path):
    sc = with_smooth(load_scenario("paper"), jerk=(math.inf, 50.0, 60.0), smooth_ends=True)
    text = scenario_to_toml(sc)
    assert "jerk_limits = [inf, 50.0, 60.0]" in text and "smooth_ends = true" in text
    p = tmp_path / "r.toml"
    p.write_text(text)
    back = load_scenario(str(p))
    assert back.robots == sc.robots and back.planner.smooth_ends


def test_spatial_smooth_fields_round_trip(tmp_path):
    sc = load_scenario("ur5-pair")
    rob = tuple(dataclasses.replace(r, jerk_limits=(500.0,) * 6) for r in sc.robots)
    sc = dataclasses.replace(sc, robots=rob)
    assert sc.robots[0].jerk_limits == (500.0,) * 6
    p = tmp_path / "r.toml"
    p.write_text(scenario_to_toml(sc))
    back = load_scenario(str(p))
    assert back.robots[0].jerk_limits == (500.0,) * 6 and back.robots[1].torque_rate_limits is None
    with pytest.raises(ColiftError, match=r"robots\['left'\]\.jerk_limits"):
        dataclasses.replace(sc.robots[0], jerk_limits=(1.0, -2.0, 1.0, 1.0, 1.0, 1.0))
