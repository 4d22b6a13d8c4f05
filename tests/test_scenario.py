"""Scenario loading and validation: every bad input names its field and value."""

from __future__ import annotations

import math
import tomllib

import pytest
from conftest import DELETE, paper_dict, variant

from colift import ScenarioError, load_scenario, scenario_from_dict
from colift.scenario import embedded_names, scenario_to_toml


def test_paper_is_embedded_and_matches_table1(paper):
    assert "paper" in embedded_names()
    assert paper.name == "paper"
    assert paper.grid_points == 1001
    for r in paper.robots:
        assert r.link_lengths == (1.6, 1.4, 0.25)
        assert r.link_masses == (7.0, 5.0, 3.0)
        # defaults: uniform rods
        assert r.link_com == pytest.approx((0.8, 0.7, 0.125))
        rods = tuple(m * L * L / 12 for m, L in zip(r.link_masses, r.link_lengths, strict=True))
        assert r.link_inertia == pytest.approx(rods)
    assert math.isinf(paper.limits.internal_force)


def test_show_roundtrips(paper):
    text = scenario_to_toml(paper)
    again = scenario_from_dict(tomllib.loads(text))
    assert again == paper


def test_load_from_path(tmp_path):
    p = tmp_path / "cell.toml"
    p.write_text(scenario_to_toml(load_scenario("paper")))
    sc = load_scenario(p)
    assert sc.robots[1].name == "right"


BAD = [
    ({"robots[0].link_lengths": [1.6, 1.4]}, "robots[0].link_lengths", "expected 3 values"),
    ({"robots[1].torque_limits": [500.0, -1.0, 80.0]}, "robots[1].torque_limits[1]", "positive"),
    ({"object.mass": 0.0}, "object.mass", "positive"),
    ({"object.mass": float("nan")}, "object.mass", "finite"),
    ({"object.inertia": float("inf")}, "object.inertia", "finite"),
    ({"robots[0].base": [0.0, float("nan")]}, "robots[0].base[1]", "finite"),
    ({"robots[0].link_masses": [7.0, 0.0, 3.0]}, "robots[0].link_masses[1]", "positive"),
    ({"robots[0].elbow": 0}, "robots[0].elbow", "1 or -1"),
    ({"robots[0].grasp_angle": "zero"}, "robots[0].grasp_angle", "expected a number"),
    ({"object.mass": DELETE}, "object.mass", "missing"),
    ({"robots[0].torque_limits": DELETE}, "robots[0].torque_limits", "missing"),
    ({"object.colour": "red"}, "object.colour", "unknown field"),
    ({"robots[0].payload": 1.0}, "robots[0].payload", "unknown field"),
    ({"path.kind": "circle"}, "path.kind", "'line' or 'spline'"),
    ({"grid.points": 2}, "grid.points", "at least 3"),
    ({"limits.internal_force": -5.0}, "limits.internal_force", "not be negative"),
    ({"limits.grasp_force": float("nan")}, "limits.grasp_force", "finite"),
    ({"planner.mvc_cap": 0.0}, "planner.mvc_cap", "positive"),
]


@pytest.mark.parametrize("changes, field, text", BAD)
def test_bad_fields_name_field_and_value(changes, field, text):
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(variant(**changes))
    assert ei.value.field == field
    assert text in str(ei.value)


@pytest.mark.parametrize("count", [0, 1])
def test_at_least_two_robots(count):
    # issue 10 §1: any number of robots >= 2 (this test used to refuse 3 as well)
    d = paper_dict()
    d["robots"] = d["robots"][:count]
    with pytest.raises(ScenarioError, match="at least 2 robots are needed, got") as ei:
        scenario_from_dict(d)
    assert ei.value.field == "robots" and "\n" not in str(ei.value)


def test_duplicate_robot_names():
    with pytest.raises(ScenarioError, match="unique"):
        scenario_from_dict(variant(**{"robots[1].name": "left"}))


def test_unreadable_toml(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("name = 'x'\n[object\nmass = 1\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(p)


def test_missing_file_lists_embedded():
    with pytest.raises(
        ScenarioError,
        match="embedded scenarios: asym, curve, panda-pair, paper, paper-uncertain, stretch, "
        "trio, "
        "ur10-trio, ur5-pair, ur5-pair-smooth",
    ):
        load_scenario("/no/such/file.toml")


@pytest.mark.parametrize("name", ["paper", "curve", "asym"])
def test_embedded_scenarios_load(name):
    assert load_scenario(name).name == name


def test_fuzzy_table_is_validated():
    with pytest.raises(ScenarioError, match="fuzzy.accumulate"):
        scenario_from_dict(variant(**{"fuzzy.accumulate": "mean"}))
    for bad in ([1, 3], [7, 7], [], 1):
        with pytest.raises(ScenarioError, match="fuzzy.elements"):
            scenario_from_dict(variant(**{"fuzzy.elements": bad}))
    assert scenario_from_dict(variant(**{"fuzzy.elements": [2, 8]})).fuzzy.elements == (2, 8)
    with pytest.raises(ScenarioError, match="fuzzy.colour"):
        scenario_from_dict(variant(**{"fuzzy.colour": 1}))
    sc = scenario_from_dict(variant(**{"fuzzy.max_iter": 5, "fuzzy.zeta_scale": 50.0}))
    assert sc.fuzzy.max_iter == 5 and sc.fuzzy.zeta_scale == 50.0


# ------------------------------------------------------------------ joint limits of every kind


def _kind_dict(kind: str) -> tuple[dict, str, int]:
    """A scenario document of ``kind``, the field prefix of its first robot, its joints."""
    if kind == "planar":
        return paper_dict(), "robots[0]", 3
    d = tomllib.loads(scenario_to_toml(load_scenario("ur5-pair")))
    return d, f"robots[{d['robots'][0]['name']!r}]", 6


@pytest.mark.parametrize("kind", ["planar", "spatial"])
@pytest.mark.parametrize(
    "key, value, refused",
    [
        pytest.param(
            "torque_limits",
            1e10,
            "must be at most 1e+09 N·m, got 10000000000.0",
            id="torque-1e10-refused",
        ),
        pytest.param(
            "velocity_limits",
            1e9,
            "must be at most 1e+06 (or inf for no limit), got 1000000000.0",
            id="velocity-1e9-refused",
        ),
        pytest.param("velocity_limits", math.inf, None, id="velocity-inf-accepted"),
    ],
)
def test_joint_limits_are_validated_alike_for_every_kind(kind, key, value, refused):
    """One rule for both kinds (issue 24 item 5): torque limits at most 1e9 N·m, rate
    limits at most 1e6 or inf (that joint unlimited)."""
    d, prefix, n = _kind_dict(kind)
    lims = [3.0] * n
    lims[1] = value
    d["robots"][0][key] = lims
    if refused is None:
        assert scenario_from_dict(d).robots[0].velocity_limits == tuple(lims)
        return
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict(d)
    assert ei.value.field == f"{prefix}.{key}[1]"
    assert str(ei.value) == f"{prefix}.{key}[1]: {refused}"


def test_an_unlimited_joint_velocity_plans_end_to_end():
    """Spatial velocity limits given with one ``inf`` (the others the URDF's): no row for
    that joint, the same plan as with a limit too large to bind, and the value survives
    the resolved TOML."""
    from colift import plan

    d = tomllib.loads(scenario_to_toml(load_scenario("ur5-pair").with_grid(41)))
    vel = list(d["robots"][0]["velocity_limits"])
    T = {}
    for v in (1e6, math.inf):
        vel[3] = v
        d["robots"][0]["velocity_limits"] = vel
        sc = scenario_from_dict(d)
        res = plan(sc, "none")
        assert res.ok, res.message
        T[v] = res.traversal_time
    assert sc.robots[0].velocity_limits[3] == math.inf
    assert f"{sc.robots[0].name}.{sc.robots[0].joint_names[3]} (velocity)" not in (
        res.binding_joints()
    )
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(sc))) == sc
    assert T[math.inf] == pytest.approx(T[1e6], rel=1e-9)
