"""The MuJoCo verdict: each check's ``ok`` follows its own value and its own limit.

The 30 % negative control in ``test_simulate.py`` fails every check at once, so it
cannot tell whether each ``ok`` is computed from the right value and limit. Here the
same `none` plan of `paper` is replayed slightly too fast (or slow), where only some
checks fail, and every check is judged from the recorded time series by the test.

The limits are the documented ones (README, "Simulation": feed-forward only, position
≤ 5 mm, angle ≤ 0.5°, requested torque within its limit up to 1e-6; with PD, ≤ 1 mm,
≤ 0.1°, requested feed-forward plus feedback within 5 % of the limit).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from colift import load_scenario, plan
from colift.cli import main
from colift.output.simulate import SimSettings, simulate
from colift.results.document import result_to_dict, write_json

DOCUMENTED = {
    "none": {
        "panel_position_error_mm": 5.0,
        "panel_angle_error_deg": 0.5,
        # the plan passed its continuous-time check with tolerance 1e-3, and the replay
        # uses the plan's exact torques between grid points (colift.export.sample_at)
        "requested_torque_use": 1.0 + 1e-6 + 1e-3,
    },
    "pd": {
        "panel_position_error_mm": 1.0,
        "panel_angle_error_deg": 0.1,
        "requested_torque_use": 1.05,
    },
}
#: (feedback, time scale): on `paper` at 201 points these give every pattern needed
#: below (measured: none 1.003 fails the position only, pd 1.0 has a torque use
#: between the PD position limit and its own, pd 1.02 fails every check)
REPLAYS = [
    ("none", 1.0),
    ("none", 1.003),
    ("none", 1.01),
    ("pd", 1.0),
    ("pd", 1.015),
    ("pd", 1.02),
]


@pytest.fixture(scope="module")
def replays():
    sc = load_scenario("paper").with_grid(201)
    doc = result_to_dict(plan(sc, "none"))
    U = np.array([r.torque_limits for r in sc.robots])
    out = {}
    for fb, k in REPLAYS:
        out[fb, k] = simulate(doc, SimSettings(feedback=fb, time_scale=k))
    return doc, U, out


def _own_values(sim, U):
    """Each limited check's value, recomputed by the test from the recorded series."""
    ser = sim.series
    panel, ref = np.asarray(ser["panel"]), np.asarray(ser["panel_ref"])
    pos = np.linalg.norm(panel[:, :2] - ref[:, :2], axis=1).max() * 1e3
    dth = np.mod(panel[:, 2] - ref[:, 2] + np.pi, 2 * np.pi) - np.pi
    ang = np.degrees(np.abs(dth)).max()
    use = (np.abs(np.asarray(ser["tau_req"])) / U[None]).max()
    return {
        "panel_position_error_mm": pos,
        "panel_angle_error_deg": ang,
        "requested_torque_use": use,
    }


@pytest.mark.parametrize("fb, k", REPLAYS)
def test_each_check_follows_its_own_value_and_limit(replays, fb, k):
    _, U, sims = replays
    sim = sims[fb, k]
    own = _own_values(sim, U)
    for name, chk in sim.checks.items():
        if name == "mujoco_warnings":  # a count of MuJoCo's own warnings, limit 0
            assert chk["limit"] == 0 and chk["ok"] is (chk["value"] <= 0), chk
        elif name == "contacts":  # pairs MuJoCo finds touching, limit 0 (test_contacts.py)
            assert chk["limit"] == 0 and chk["ok"] is (chk["value"] <= 0), chk
            assert chk["value"] == len(chk["pairs"]) == len(sim.contacts.touching)
        elif name in DOCUMENTED[fb]:
            assert chk["limit"] == pytest.approx(DOCUMENTED[fb][name], rel=1e-12), name
            # the recorded series are sampled every `record_every` steps; the torque
            # use is taken over every step, so it can only be larger than the samples
            if name == "requested_torque_use":
                assert chk["value"] >= own[name] - 1e-12
                assert chk["value"] == pytest.approx(own[name], rel=2e-3)
            else:
                assert chk["value"] == pytest.approx(own[name], rel=1e-9, abs=1e-12)
            assert chk["ok"] is (chk["value"] <= chk["limit"]), (name, chk)
        else:  # the internal-wrench deviations are reported, not judged
            assert chk["limit"] is None and chk["ok"] is True, (name, chk)
    assert set(DOCUMENTED[fb]) <= set(sim.checks)
    assert sim.passed is all(c["ok"] for c in sim.checks.values())


def test_replays_pass_and_fail_checks_independently(replays):
    """The patterns that make the test above able to fail: every limited check is seen
    both passing and failing, and some replay fails one check while passing another."""
    _, _, sims = replays
    seen: dict[str, set[bool]] = {}
    mixed = []
    for key, sim in sims.items():
        # MuJoCo's warning count never trips on these replays (tests/test_resources.py
        # makes it fail on an unstable one), nor do its contacts (tests/test_contacts.py)
        oks = {
            n: c["ok"]
            for n, c in sim.checks.items()
            if c["limit"] is not None and n not in ("mujoco_warnings", "contacts")
        }
        for n, ok in oks.items():
            seen.setdefault(n, set()).add(ok)
        if len(set(oks.values())) == 2:
            mixed.append(key)
    assert all(v == {True, False} for v in seen.values()), seen
    assert ("none", 1.003) in mixed  # 7.9 mm (fails 5 mm), 0.34° (passes 0.5°)
    assert not sims["none", 1.003].passed and sims["none", 1.0].passed


@pytest.mark.parametrize("value", ["0", "-1", "nan", "inf", "fast"])
def test_time_scale_refused_on_an_existing_result_file(tmp_path, capsys, replays, value):
    """The file is a valid result, so the only thing wrong is --time-scale: the error
    must name it and its value, not fail later on the scaled clock (t / 0)."""
    doc, _, _ = replays
    src = tmp_path / "plan.json"
    write_json(src, doc)
    json.loads(src.read_text())  # a valid file
    out = tmp_path / "sim.json"
    code = main(["simulate", str(src), "--time-scale", value, "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "time-scale" in lines[0] or "time_scale" in lines[0]
    assert value in lines[0]
    assert not out.exists()
    # the same file with a valid scale is simulated (so the refusal above was the scale)
    assert main(["simulate", str(src), "--time-scale", "1.0"]) == 0
