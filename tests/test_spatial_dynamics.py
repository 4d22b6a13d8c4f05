"""Path dynamics M, Q, G, R against RNEA at (q, q′ṡ, q′s̈ + q″ṡ²), the CRBA mass matrix
and Pinocchio's Coriolis matrix."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
from test_spatial_ik import DEMO_PATH, LEFT, tool_samples

from colift.robots.spatial.dynamics import path_dynamics_spatial
from colift.robots.spatial.ik import joint_path_spatial
from colift.robots.spatial.robot import load_arm


def _setup(friction=None):
    spec = dataclasses.replace(LEFT, friction=friction)
    arm = load_arm(spec)
    jp = joint_path_spatial(arm, tool_samples(spec, DEMO_PATH, np.linspace(0, 1, 31)))
    return arm, jp, path_dynamics_spatial(arm, jp)


def test_coefficients_reproduce_rnea_along_the_path():
    fr = (0.5, 0.4, 0.3, 0.2, 0.1, 0.05)
    arm, jp, dy = _setup(fr)
    data = arm.model.createData()
    rng = np.random.default_rng(3)
    for k in range(len(jp.q)):
        sd, sdd = rng.uniform(0.1, 4), rng.uniform(-10, 10)
        tau = pin.rnea(arm.model, data, jp.q[k], jp.dq[k] * sd, jp.dq[k] * sdd + jp.ddq[k] * sd**2)
        tau = tau + np.array(fr) * jp.dq[k] * sd
        mine = dy.M[k] * sdd + dy.Q[k] * sd**2 + dy.R[k] * sd + dy.G[k]
        assert np.allclose(mine, tau, rtol=0, atol=1e-9)


def test_against_crba_and_coriolis_matrix():
    arm, jp, dy = _setup()
    data = arm.model.createData()
    for k in (0, 15, 30):
        q, dq, ddq = jp.q[k], jp.dq[k], jp.ddq[k]
        D = pin.crba(arm.model, data, q)
        D = np.triu(D) + np.triu(D, 1).T
        C = pin.computeCoriolisMatrix(arm.model, data, q, dq)
        G = pin.computeGeneralizedGravity(arm.model, data, q)
        assert np.allclose(dy.M[k], D @ dq, rtol=0, atol=1e-10)
        assert np.allclose(dy.Q[k], D @ ddq + C @ dq, rtol=0, atol=1e-10)
        assert np.allclose(dy.G[k], G, rtol=0, atol=1e-10)
