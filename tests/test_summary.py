"""The plan summary says what the scenario is, and where to go faster."""

from __future__ import annotations

import pytest

from colift import load_scenario
from colift.cli import main


def _pose(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


@pytest.mark.parametrize("name", ["paper", "curve"])
def test_first_line_names_panel_mass_and_path_endpoints(name, capsys):
    sc = load_scenario(name)
    assert main(["plan", name, "--grid", "51"]) == 0
    lines = capsys.readouterr().out.splitlines()
    first = lines[0]
    assert first.startswith(f"{sc.name}: ")
    assert f"panel {sc.mass:g} kg" in first
    assert f"{sc.path.kind} path" in first
    start, end = sc.path.waypoints[0], sc.path.waypoints[-1]
    assert f"from (x, y, θ) = {_pose(start)} to {_pose(end)}" in first
    assert f"{len(sc.robots)} robots ({', '.join(sc.robot_names)})" in first
    # strategy none closes with the pointer to the exact optimum
    assert lines[-1].split() == [
        "faster", "colift", "plan", name, "--strategy", "optimal",
        "(exact", "optimal", "internal", "forces)",
    ]  # fmt: skip


def test_no_hint_when_the_strategy_is_already_optimal(capsys):
    assert main(["plan", "paper", "--grid", "51", "--strategy", "optimal"]) == 0
    out = capsys.readouterr().out
    assert "--strategy optimal" not in out
    assert out.splitlines()[0].startswith("paper: panel ")
