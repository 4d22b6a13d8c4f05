"""The node torques and grasp wrenches of every payload of a set along one plan
(``recompute_torques_many``: what no payload changes, ``ṡ``, ``Bη`` and ``dη``, formed
once). Oracle: each payload's own ``recompute_torques``, and eq. (21) written out by
hand; planar and spatial. Planted one-line bugs (:data:`MUTATIONS`) must fail.
"""

from __future__ import annotations

import sys
import tomllib
import types
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from colift import build_problem, plan, scenario_from_dict
from colift.problem import torques

UNC = {
    "paper": {"mass": [17.0, 26.0], "com": [[-0.06, 0.06], [0.0, 0.0]]},
    "ur5-pair": {"mass": [3.0, 5.0], "com": [[-0.02, 0.02], [0, 0], [0, 0]]},
}


def _along(name: str):
    d = tomllib.loads(resources.files("colift.scenarios").joinpath(f"{name}.toml").read_text())
    d["grid"] = {"points": 31}
    d["object"]["uncertainty"] = UNC[name]
    sc = scenario_from_dict(d)
    res = plan(sc, "optimal", check=False)
    pb = build_problem(sc, res.s)
    return pb.payload_problems(), np.append(res.sddot, res.sddot_end), res.sdot**2, res.eta


@pytest.fixture(scope="module", params=list(UNC))
def along(request):
    return _along(request.param)


def _same(mod, problems, u, x, eta) -> None:
    got = mod.recompute_torques_many(problems, u, x, eta)
    assert len(got) == len(problems) >= 3
    for p, (tau, F) in zip(problems, got, strict=True):
        want_tau, want_F = torques.recompute_torques(p, u, x, eta)
        np.testing.assert_array_equal(tau, want_tau)
        np.testing.assert_array_equal(F, want_F)
        # eq. (21) by hand, to round-off
        sd = np.sqrt(x)
        hand = p.a * u[:, None] + p.b * x[:, None] + p.c + p.r * sd[:, None]
        hand = hand + np.einsum("njk,nk->nj", p.d, eta)
        np.testing.assert_allclose(tau, hand, rtol=0, atol=1e-9 * np.abs(hand).max())
        F_hand = np.einsum("nij,nj->ni", p.grasp.Wpinv, p.wrench.at(u, x))
        F_hand = F_hand + np.einsum("nij,nj->ni", p.grasp.B, eta)
        np.testing.assert_allclose(F, F_hand, rtol=0, atol=1e-9 * np.abs(F_hand).max())


def test_every_payloads_torques_are_its_own(along) -> None:
    _same(torques, *along)


MUTATIONS = {
    "the first payload's rows for all": (
        "tau = pb.a * u[:, None] + pb.b * x[:, None] + pb.c + pb.r * sd[:, None]",
        "tau = first.a * u[:, None] + pb.b * x[:, None] + pb.c + pb.r * sd[:, None]",
    ),
    "the first payload's wrench for all": ("F0 = pb.wrench.at(u, x)", "F0 = first.wrench.at(u, x)"),
    "no internal wrench in the torques": ("tau += d_eta", "tau += 0.0 * d_eta"),
}


def _mutant(old: str, new: str) -> types.ModuleType:
    src = Path(torques.__file__).read_text()
    assert src.count(old) == 1, old
    name = "colift.problem._torques_mutant"
    mod = types.ModuleType(name)
    mod.__package__ = "colift.problem"
    sys.modules[name] = mod
    try:
        exec(compile(src.replace(old, new), torques.__file__, "exec"), mod.__dict__)
    finally:
        del sys.modules[name]
    return mod


@pytest.mark.parametrize("bug", list(MUTATIONS))
def test_a_planted_bug_is_caught(bug, along) -> None:
    mod = _mutant(*MUTATIONS[bug])  # (outside: a line not found must fail)
    with pytest.raises(AssertionError):
        _same(mod, *along)
