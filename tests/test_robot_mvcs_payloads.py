"""Each robot's own MVC of a payload set's plan is that of its nominal panel's rows
(``robot_mvcs`` takes the problem's own joint rows, the set's first payload's, and
forms no other). Oracle: ``robot_mvcs`` of the nominal problem alone (no other
payload's rows to leave out), to the bit, planar and spatial, with and without the
internal wrench; on ``paper`` the rows of another payload give other curves.
"""

from __future__ import annotations

import tomllib
from importlib import resources

import numpy as np
import pytest

from colift import build_problem, plan, scenario_from_dict
from colift.problem.boxes import torque_box
from colift.problem.mvc import robot_mvcs

UNC = {
    "paper": {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]},
    "ur5-pair": {"mass": [3.0, 5.0], "com": [[-0.02, 0.02], [0, 0], [0, 0]]},
}


@pytest.mark.parametrize("name", list(UNC))
def test_a_payload_sets_robot_mvcs_are_its_nominal_panels(name) -> None:
    d = tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())
    d["grid"] = {"points": 31}
    d["object"]["uncertainty"] = UNC[name]
    sc = scenario_from_dict(d)
    res = plan(sc, "optimal", check=False)
    pb = build_problem(sc, res.s)
    alone = pb.payload_problems()[0]
    assert not alone.others and pb.others
    for eta in (None, res.eta):
        got = robot_mvcs(pb, eta, 50.0, box=torque_box(pb))
        np.testing.assert_array_equal(got, robot_mvcs(pb, eta, 50.0))
        np.testing.assert_array_equal(got, robot_mvcs(alone, eta, 50.0))
        if name == "paper":  # another payload's rows give other curves there (the
            # UR5s' own MVCs are set by their velocity limits, the same for every panel)
            other = pb.payload_problems()[2]
            assert not np.array_equal(got, robot_mvcs(other, eta, 50.0))
