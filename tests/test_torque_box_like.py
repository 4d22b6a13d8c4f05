"""The torque rows of a tightening replan from the first plan's (``torque_box(pb,
like=...)``: only the limits formed again). Oracle: the rows formed from scratch, to the
bit, for a payload set and a single panel, planar and spatial, with viscous friction
too. Planted one-line bugs (:data:`MUTATIONS`) must fail.
"""

from __future__ import annotations

import dataclasses
import sys
import tomllib
import types
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from colift import build_problem, scenario_from_dict
from colift.problem import boxes

UNC = {
    "paper": {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]},
    "ur5-pair": {"mass": [3.0, 5.0], "com": [[-0.02, 0.02], [0, 0], [0, 0]]},
}


def _problems():
    out = []
    for name, unc in UNC.items():
        d = tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())
        d["grid"] = {"points": 21}
        out.append(build_problem(scenario_from_dict(d)))
        d["object"]["uncertainty"] = unc
        out.append(build_problem(scenario_from_dict(d)))
    pb = out[1]  # with viscous friction on paper's uncertain panel
    fr = dataclasses.replace(pb, r=np.full_like(pb.a, 0.7))
    return out + [fr]


@pytest.fixture(scope="module")
def problems():
    return _problems()


def _same(mod, problems) -> None:
    for pb in problems:
        scale = np.linspace(0.8, 1.0, pb.N)
        tight = dataclasses.replace(pb, row_scale=scale)
        got = mod.torque_box(tight, like=mod.torque_box(pb))
        want = boxes.torque_box(tight)
        for f in ("A", "Bx", "C", "D", "mid0", "mid1", "rad0", "rad1"):
            np.testing.assert_array_equal(getattr(got, f), getattr(want, f))
        assert got.labels == want.labels
        assert not np.array_equal(got.rad0, boxes.torque_box(pb).rad0)  # (limits moved)


def test_the_rows_from_the_first_plans_are_those_from_scratch(problems) -> None:
    _same(boxes, problems)


MUTATIONS = {
    "the first plan's limits kept": (
        "return replace(like, rad0=rad0)",
        "return replace(like, rad0=like.rad0)",
    ),
    "the nominal payload's limits only": (
        "P = len(pb.payload_problems())",
        "P = len(pb.others)",
    ),
}


def _mutant(old: str, new: str) -> types.ModuleType:
    src = Path(boxes.__file__).read_text()
    assert src.count(old) == 1, old
    name = "colift.problem._boxes_mutant"
    mod = types.ModuleType(name)
    mod.__package__ = "colift.problem"
    sys.modules[name] = mod
    try:
        exec(compile(src.replace(old, new), boxes.__file__, "exec"), mod.__dict__)
    finally:
        del sys.modules[name]
    return mod


@pytest.mark.parametrize("bug", list(MUTATIONS))
def test_a_planted_bug_is_caught(bug, problems) -> None:
    mod = _mutant(*MUTATIONS[bug])  # (outside: a line not found must fail)
    with pytest.raises((AssertionError, ValueError)):
        _same(mod, problems)
