"""Acceptance: the public ur5-demo reference (an independent Pinocchio + cvxpy solver),
through colift's own pipeline: ``load_scenario`` → ``build_problem``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from colift import build_problem, load_scenario

SHARED = Path(__file__).resolve().parent / "data"  # copied from the project's shared reference
TOML = SHARED / "ur5-demo.toml"
REF = SHARED / "ur5-demo.ref.json"


#: the reference prints 6 decimals (or 6 significant digits): agreement to rounding
ATOL = 6e-7


@pytest.fixture(scope="module")
def demo():
    return build_problem(load_scenario(TOML)), json.loads(REF.read_text())


def test_q_at_s0_both_arms(demo):
    pb, ref = demo
    for i, name in enumerate(("left", "right")):
        assert pb.index.names[i] == name
        assert np.allclose(pb.joints[i].q[0], ref["q_s0"][name], atol=ATOL, rtol=0)


def test_left_arm_at_s_half(demo):
    pb, ref = demo
    r = ref["at_s_0.5"]
    k = 100
    assert pb.s[k] == 0.5 and len(pb.s) == ref["grid"]
    jp = pb.joints[0]
    assert np.allclose(jp.q[k], r["q_left"], atol=ATOL, rtol=0)
    assert np.allclose(jp.dq[k], r["dq_ds_left"], atol=ATOL, rtol=0)
    assert np.allclose(jp.ddq[k], r["d2q_ds2_left"], atol=ATOL, rtol=0)


def test_panel_wrench_and_torque_coefficients_at_s_half(demo):
    pb, ref = demo
    r = ref["at_s_0.5"]
    wkey = next(key for key in r if key.startswith("panel_wrench_F0"))
    tkey = next(key for key in r if key.startswith("left torques"))
    k = 100
    for name in ("A0", "B0", "C0"):
        assert np.allclose(getattr(pb.wrench, name)[k], r[wkey][name], atol=ATOL, rtol=0), name
    for name in ("a", "b", "c"):  # flat over joints: the left arm's are pb.robot(0, ·)
        coef = pb.robot(0, getattr(pb, name))
        assert np.allclose(coef[k], r[tkey][name], atol=ATOL, rtol=0), name
    # the internal-wrench map: (N, nq, k) flat over both arms' joints, k = 6(n − 1)
    assert (pb.index.nq, pb.index.k) == (12, 6)
    assert pb.d.shape == (201, 12, 6)
