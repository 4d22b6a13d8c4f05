"""Issue 9 §2: resources are bounded and announced up front."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from conftest import variant

from colift import ScenarioError, load_scenario, scenario_from_dict
from colift.cli import main
from colift.planning.diagnostics import _crawl_warning
from colift.scenario import MAX_GRID_POINTS, scenario_to_toml


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


# ---------------------------------------------------------------- the grid cap


def test_grid_cap_is_the_documented_number():
    assert MAX_GRID_POINTS == 200_001


@pytest.mark.parametrize("grid", ["200002", "10000000", "100000000000"])
def test_cli_grid_above_the_cap_is_refused_before_any_work(tmp_path, capsys, grid):
    out = tmp_path / "r.json"
    assert main(["plan", "paper", "--grid", grid, "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "grid" in line and grid in line and "200001" in line
    assert not out.exists() and not list(tmp_path.iterdir())


@pytest.mark.parametrize("grid", ["1e20", "1e22", "2.5"])
def test_cli_grid_not_an_integer(capsys, grid):
    assert main(["plan", "paper", "--grid", grid]) == 2
    line = _one_line_error(capsys)
    assert "grid" in line and grid in line


@pytest.mark.parametrize("points", ["200002", "100000000000", "1e22", "1e20"])
def test_toml_grid_points_above_the_cap(tmp_path, capsys, points):
    text = scenario_to_toml(load_scenario("paper")).replace("points = 1001", f"points = {points}")
    src = tmp_path / "big.toml"
    src.write_text(text)
    assert main(["plan", str(src)]) == 2
    line = _one_line_error(capsys)
    shown = points if "e" not in points else repr(float(points))  # TOML 1e22 is a float
    assert "grid.points" in line and shown in line


def test_with_grid_above_the_cap():
    sc = load_scenario("paper")
    with pytest.raises(ScenarioError, match=r"grid\.points: must be at most 200001, got 200002"):
        sc.with_grid(MAX_GRID_POINTS + 1)
    assert sc.with_grid(MAX_GRID_POINTS).grid_points == MAX_GRID_POINTS  # the cap itself is fine


# ---------------------------------------------------------------- the crawl warning


def test_fine_grid_start_from_rest_is_not_a_near_stop():
    # A rest-to-rest profile whose acceleration grows away from the ends,
    # ṡ² = 4·min(s, 1−s)^1.5: on a 10⁶-point grid the first interior point has
    # ṡ = 2·(1e-6)^0.75 = 6.3e-5 1/s against a peak of 2·0.5^0.75 = 1.19 1/s,
    # a ratio of 5e-5 — yet the profile only rises away from rest: no near-stop.
    s = np.linspace(0.0, 1.0, 1_000_001)
    x = 4.0 * np.minimum(s, 1.0 - s) ** 1.5
    assert np.sqrt(x[1]) / np.sqrt(x.max()) < 1e-4  # the old criterion fired here
    assert _crawl_warning(s, x) == ()


def test_real_mid_path_near_stop_is_still_reported():
    s = np.linspace(0.0, 1.0, 1001)
    x = 4.0 * np.minimum(s, 1.0 - s)
    x[400] = 1e-9  # ṡ = 3.2e-5 1/s between neighbours at ṡ ≈ 1.26 1/s
    (w,) = _crawl_warning(s, x)
    assert "nearly stops at s=0.4" in w


def test_near_stop_next_to_the_start_is_reported_when_speed_was_higher_before():
    # starting at speed 2 and nearly stopping at the second point is a real crawl
    s = np.linspace(0.0, 1.0, 101)
    x = np.full(101, 4.0)
    x[1] = 1e-8
    x[-1] = 0.0
    (w,) = _crawl_warning(s, x)
    assert "s=0.01" in w


# ---------------------------------------------------------------- simulate bounds


@pytest.fixture(scope="module")
def result31(tmp_path_factory):
    d = tmp_path_factory.mktemp("r31")
    out = d / "r.json"
    assert main(["plan", "paper", "--grid", "31", "-o", str(out)]) == 0
    return out


@pytest.mark.parametrize("ts", ["1e-4", "0.001", "0.007"])
def test_simulate_refuses_a_replay_longer_than_the_bound(result31, tmp_path, capsys, ts):
    # paper T ≈ 0.73 s, so 0.007 asks for ≈ 105 s > 100 s (200 000 steps of 0.5 ms)
    T = json.loads(result31.read_text())["traversal_time"]
    assert T / float(ts) > 100.0
    out = tmp_path / "sim.json"
    capsys.readouterr()
    assert main(["simulate", str(result31), "--time-scale", ts, "-o", str(out)]) == 2
    line = _one_line_error(capsys)
    assert "time_scale" in line and ts.replace("1e-4", "0.0001") in line and "100 s" in line
    assert not out.exists()


def test_simulate_refuses_an_absurdly_fast_replay(result31, capsys):
    capsys.readouterr()
    assert main(["simulate", str(result31), "--time-scale", "1e300"]) == 2
    line = _one_line_error(capsys)
    assert "time_scale" in line and "1000" in line


def test_unstable_run_leaves_no_mujoco_log_and_is_reported(tmp_path, monkeypatch, capsys):
    # torque limits of 1e9 N·m give a 10 ms plan; replayed 100 times slower its huge
    # torques act for ~1 s and MuJoCo's accelerations blow up (it warns and resets)
    d = variant(**{"grid.points": 31})
    for r in d["robots"]:
        r["torque_limits"] = [1e9, 1e9, 1e9]
    src = tmp_path / "strong.toml"
    src.write_text(scenario_to_toml(scenario_from_dict(d)))
    res = tmp_path / "strong.json"
    assert main(["plan", str(src), "-o", str(res)]) == 0
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    out = cwd / "sim.json"
    capsys.readouterr()
    assert main(["simulate", str(res), "--time-scale", "0.01", "-o", str(out)]) == 1
    text = capsys.readouterr().out
    assert "WARNING (MuJoCo)" in text and "unstable" in text
    assert sorted(p.name for p in cwd.iterdir()) == ["sim.json"]  # no MUJOCO_LOG.TXT
    doc = json.loads(out.read_text())
    assert doc["checks"]["mujoco_warnings"]["value"] >= 1 and not doc["passed"]
    assert any("unstable" in w for w in doc["mujoco_warnings"])


def test_mujoco_warning_handler_is_restored(result31):
    import mujoco

    from colift.output.simulate import SimSettings, simulate

    before = mujoco.get_mju_user_warning()
    simulate(json.loads(result31.read_text()), SimSettings(time_scale=1000.0))
    assert mujoco.get_mju_user_warning() is before


def test_huge_torque_limits_are_refused_not_overflowed(capsys, tmp_path):
    d = variant(**{"robots[0].torque_limits": [500.0, 1e300, 80.0]})
    with pytest.raises(
        ScenarioError, match=r"robots\[0\]\.torque_limits\[1\]: must be at most 1e\+09"
    ):
        scenario_from_dict(d)


def test_largest_torque_limit_plans_without_runtime_warnings():
    from colift import plan

    d = variant(**{"grid.points": 31})
    for r in d["robots"]:
        r["torque_limits"] = [1e9, 1e9, 1e9]
    sc = scenario_from_dict(d)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for strategy in ("none", "optimal", "fuzzy"):
            assert plan(sc, strategy).status == "ok"


def test_a_profile_slow_everywhere_is_reported():
    """No valley, but ṡ ≤ 2e-8 1/s along the whole path (T ~ 1e8 s): said plainly.
    A slow but sane profile (peak 1e-3 1/s) is not."""
    s = np.linspace(0.0, 1.0, 101)
    x = 4e-16 * np.minimum(s, 1.0 - s) + 1e-18
    (w,) = _crawl_warning(s, x)
    assert "nearly stops everywhere" in w
    assert _crawl_warning(s, 1e-6 * np.minimum(s, 1.0 - s) + 1e-8) == ()


def test_a_smooth_plan_is_costed_with_its_sequential_lp(monkeypatch):
    """A smooth plan's sequential LP needs far more memory per point than the
    time-optimal plan (measured: 380 kB per point for `ur5-pair-smooth` with `optimal`,
    against 32 kB for `ur5-pair`; the numbers in colift.planning.resources): at 5001
    points and a 1 GB budget `ur5-pair` plans with `optimal` and `ur5-pair-smooth` is
    refused, with the points that fit; with `none` both plan."""
    from colift.planning.resources import BASE, BUDGET_ENV, check_memory, estimate_bytes

    monkeypatch.setenv(BUDGET_ENV, "1G")
    plain = load_scenario("ur5-pair").with_grid(5001)
    smooth = load_scenario("ur5-pair-smooth").with_grid(5001)
    check_memory(plain, ["optimal"])
    check_memory(smooth, ["none"])
    with pytest.raises(ScenarioError, match=r"grid\.points.*5001 points.*at most \d+ points fit"):
        check_memory(smooth, ["optimal"])
    # the measured growth, 380 kB per point, must not exceed the estimate by more than 20 %
    est = (estimate_bytes(smooth, "optimal") - BASE) / smooth.grid_points
    assert 380_000 / 1.2 <= est <= 380_000 * 1.2
