"""Every plan replayed in MuJoCo; a deliberately wrong plan must fail."""

from __future__ import annotations

import json

import numpy as np
import pytest

from colift import load_scenario, plan
from colift.cli import main
from colift.output.simulate import SimSettings, simulate
from colift.problem.problem import build_problem
from colift.problem.torques import recompute_torques
from colift.results.document import result_to_dict
from colift.robots.planar.mjcf import build_mjcf
from colift.strategies import strategy_names


@pytest.fixture(scope="module", params=["paper", "curve", "asym"])  # asym: friction
def scenario(request):
    return load_scenario(request.param).with_grid(501)


@pytest.mark.parametrize("strategy", strategy_names())
def test_every_strategy_passes_in_mujoco(scenario, strategy):
    res = plan(scenario, strategy)
    assert res.status == "ok"
    doc = result_to_dict(res)
    for fb in ("none", "pd"):
        sim = simulate(doc, SimSettings(feedback=fb))
        assert sim.passed, (strategy, fb, sim.checks)
        assert sim.final_state["weld_residual_mm"] < 0.05
        # the welds carry the planned internal wrench (away from the torque jumps)
        dev = np.abs(sim.series["F_int_sim"] - sim.series["F_int_plan"]).max(axis=(1, 2))
        assert np.median(dev) < 1.0


def test_thirty_percent_faster_fails(paper):
    """The same profile 30 % faster: it needs torques beyond the limits, and the planned
    torques replayed on the faster clock leave the panel behind."""
    sc = paper.with_grid(501)
    pb = build_problem(sc)
    res = plan(sc, "none", problem=pb)
    k = 1.3
    u = np.append(res.sddot, res.sddot_end) * k**2
    need, _ = recompute_torques(pb, u, (res.sdot * k) ** 2, res.eta)
    U = pb.limits  # flat over joints (issue 10: joint arrays are (N, nq))
    assert (np.abs(need) / U).max() > 1.2
    sim = simulate(result_to_dict(res), SimSettings(time_scale=k))
    assert not sim.passed
    assert sim.checks["panel_position_error_mm"]["value"] > 10 * 5.0


def test_mjcf_matches_scenario(paper):
    import mujoco

    text = build_mjcf(paper, [np.zeros(3)] * 2, np.zeros(3), SimSettings())
    m = mujoco.MjModel.from_xml_string(text)
    assert m.nu == 6 and m.neq == 2 and m.nv == 9
    assert np.allclose(m.opt.gravity, [0, -paper.gravity, 0])
    # the motors reach the limit plus the plan's acceptance tolerance between grid points
    margin = 1 + paper.planner.tolerance
    assert np.allclose(m.actuator_ctrlrange[0], [-500 * margin, 500 * margin])
    assert m.body("left_link2").mass[0] == pytest.approx(5.0)
    assert m.body("panel").mass[0] == pytest.approx(paper.mass)
    assert m.body("left_link1").inertia[2] == pytest.approx(7.0 * 1.6**2 / 12)


def test_cli_simulate_and_plan_simulate(tmp_path, capsys):
    out = tmp_path / "plan.json"
    assert main(["plan", "paper", "--grid", "301", "-o", str(out), "--simulate"]) == 0
    assert "verdict: PASS" in capsys.readouterr().out
    sim_out = tmp_path / "sim.json"
    assert main(["simulate", str(out), "--feedback", "pd", "-o", str(sim_out)]) == 0
    doc = json.loads(sim_out.read_text())
    assert doc["passed"] and "position_error_mm" in doc["series"]
    assert main(["simulate", str(out), "--time-scale", "1.3"]) == 1
    assert "verdict: FAIL" in capsys.readouterr().out


def test_cli_simulate_bad_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["simulate", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "not valid JSON" in err and len(err.strip().splitlines()) == 1
    assert main(["simulate", str(tmp_path / "missing.json")]) == 2
    part = tmp_path / "part.json"
    part.write_text(json.dumps({"status": "ok"}))
    assert main(["simulate", str(part)]) == 2
    assert "missing" in capsys.readouterr().err


def test_bad_simulation_settings_are_named():
    from colift import ColiftError

    for kw, field in (
        (dict(time_scale=0.0), "time_scale"),
        (dict(timestep=float("nan")), "timestep"),
        (dict(feedback="p"), "feedback"),
        (dict(record_every=0), "record_every"),
    ):
        with pytest.raises(ColiftError, match=f"simulate.{field}"):
            SimSettings(**kw)
    assert main(["simulate", "x.json", "--time-scale", "0"]) == 2
