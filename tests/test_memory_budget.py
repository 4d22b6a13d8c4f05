"""Issue 24 §6: a plan that would exceed the memory budget is refused up front, in one
line (``colift plan ur5-pair --grid 200001`` took 114 s and 4.8 GB before)."""

from __future__ import annotations

import pytest

import colift.planning.plan as plan_module
from colift import load_scenario
from colift.cli import main
from colift.errors import ScenarioError
from colift.planning import resources
from colift.planning.analysis import compare, tradeoff
from colift.planning.plan import plan
from colift.scenario import MAX_GRID_POINTS

#: the measurements of resources' docstring: kB of resident memory per grid point
MEASURED = {
    ("paper", "none"): 14.99,
    ("trio", "none"): 20.95,
    ("ur5-pair", "none"): 25.33,
    ("ur10-trio", "none"): 34.87,
    ("paper", "optimal"): 15.75,
    ("trio", "optimal"): 25.55,
    ("ur5-pair", "optimal"): 32.26,
    ("ur10-trio", "optimal"): 38.50,
    ("paper-uncertain", "none"): 20.84,
    ("paper-uncertain", "optimal"): 22.14,
}


@pytest.fixture(autouse=True)
def _default_budget(monkeypatch):
    monkeypatch.delenv(resources.BUDGET_ENV, raising=False)


@pytest.fixture
def no_work(monkeypatch):
    """Planning fails the test: the refusal must come before any kinematics."""

    def trap(*a, **k):
        raise AssertionError("the plan started although it does not fit the budget")

    monkeypatch.setattr(plan_module, "build_problem", trap)
    import colift.planning.analysis as analysis

    monkeypatch.setattr(analysis, "build_problem", trap)


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize(("name", "strategy"), sorted(MEASURED))
def test_the_model_is_within_its_stated_error_of_each_measurement(name, strategy):
    sc = load_scenario(name).with_grid(16001)
    per_point = (resources.estimate_bytes(sc, strategy) - resources.BASE) / 16001 / 1e3
    assert -0.09 <= per_point / MEASURED[name, strategy] - 1 <= 0.17


def test_ur5_pair_at_the_cap_is_refused_in_one_line(capsys, no_work):
    assert main(["plan", "ur5-pair", "--grid", str(MAX_GRID_POINTS)]) == 2
    line = _one_line(capsys)
    assert line.startswith("colift: error: grid.points: 200001 points: planning 'ur5-pair'")
    assert "(2 robots, 12 joints; none) needs about 5." in line
    assert "more than the memory budget of 4.0 GB (default; set COLIFT_MEMORY_BUDGET" in line
    assert line.endswith("points fit")


def test_the_largest_grid_that_fits_is_accepted():
    sc = load_scenario("ur5-pair")
    with pytest.raises(ScenarioError) as err:
        resources.check_memory(sc.with_grid(MAX_GRID_POINTS), ["none"])
    fits = int(str(err.value).rsplit("at most ", 1)[1].split()[0])
    resources.check_memory(sc.with_grid(fits), ["none"])
    with pytest.raises(ScenarioError):
        resources.check_memory(sc.with_grid(fits + 1000), ["none"])


def test_paper_fits_at_the_cap():
    sc = load_scenario("paper").with_grid(MAX_GRID_POINTS)
    resources.check_memory(sc, ["none"])
    resources.check_memory(sc, ["optimal"])


def test_the_library_refuses_too(no_work):
    sc = load_scenario("ur10-trio").with_grid(MAX_GRID_POINTS)
    with pytest.raises(ScenarioError, match="memory budget"):
        plan(sc, "optimal")
    with pytest.raises(ScenarioError, match="memory budget"):
        compare(sc)
    with pytest.raises(ScenarioError, match="memory budget"):
        tradeoff(sc, [0.0])


def test_compare_costs_its_largest_plan_and_report_their_sum(monkeypatch, capsys, no_work):
    sc = load_scenario("paper").with_grid(100_001)
    one = resources.estimate_bytes(sc, "optimal")
    monkeypatch.setenv(resources.BUDGET_ENV, str(one))
    resources.check_memory(sc, ["none", "fuzzy", "optimal"])  # compare: the results only
    with pytest.raises(ScenarioError, match=r"none, fuzzy, optimal\) needs about"):
        resources.check_memory(sc, ["none", "fuzzy", "optimal"], together=True)
    import colift.output.report as report

    monkeypatch.setattr(report, "compare", plan_module.build_problem)  # the trap
    assert main(["report", "paper", "--grid", "100001", "--out", "/dev/null"]) == 2
    assert "memory budget" in _one_line(capsys)


@pytest.mark.parametrize(
    ("text", "value"), [("8G", 8 * 10**9), ("500M", 5 * 10**8), ("1.5g", 15 * 10**8), ("123", 123)]
)
def test_the_budget_from_the_environment(monkeypatch, text, value):
    monkeypatch.setenv(resources.BUDGET_ENV, text)
    assert resources.memory_budget() == value


def test_a_smaller_budget_refuses_a_small_plan(monkeypatch, capsys, no_work):
    monkeypatch.setenv(resources.BUDGET_ENV, "200M")
    assert main(["plan", "paper", "--grid", "10001"]) == 2
    line = _one_line(capsys)
    assert "memory budget of 0.2 GB (COLIFT_MEMORY_BUDGET=200M;" in line


@pytest.mark.parametrize("text", ["lots", "-1G", "0", "4 GiB"])
def test_a_bad_budget_is_one_line(monkeypatch, capsys, text):
    monkeypatch.setenv(resources.BUDGET_ENV, text)
    assert main(["plan", "paper", "--grid", "31"]) == 2
    line = _one_line(capsys)
    assert line.startswith("colift: error: COLIFT_MEMORY_BUDGET: expected a positive number")
    assert repr(text) in line
