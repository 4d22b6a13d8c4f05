"""Pinocchio-built dynamics against closed-form 2-link equations (test-only oracle)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from colift.core.dynamics import path_dynamics
from colift.core.path import sample_in_plane
from colift.robots.planar.kinematics import joint_path
from colift.robots.planar.model import build_model, make_arm


def closed_form_2link(m1, m2, l1, lc1, lc2, I1, I2, g, q, qd, qdd):
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    M11 = m1 * lc1**2 + I1 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I2
    M12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    M22 = m2 * lc2**2 + I2
    h = m2 * l1 * lc2 * s2
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    tau1 = (
        M11 * qdd[0]
        + M12 * qdd[1]
        - h * (2 * qd[0] * qd[1] + qd[1] ** 2)
        + (m1 * lc1 + m2 * l1) * g * c1
        + m2 * lc2 * g * c12
    )
    tau2 = M12 * qdd[0] + M22 * qdd[1] + h * qd[0] ** 2 + m2 * lc2 * g * c12
    return np.array([tau1, tau2])


def test_rnea_matches_closed_form_two_link(paper):
    rob = dataclasses.replace(
        paper.robots[0],
        link_masses=(7.0, 5.0, 0.0),
        link_inertia=(1.3, 0.9, 0.0),
        link_com=(0.7, 0.6, 0.0),
    )
    model = build_model(rob, 9.81)
    # the massless third link leaves a 2-link arm; drop its tiny regularising inertia
    model.inertias[3] = pin.Inertia.Zero()
    data = model.createData()
    rng = np.random.default_rng(3)
    for _ in range(25):
        q, qd, qdd = rng.uniform(-3, 3, (3, 3))
        tau = pin.rnea(model, data, q, qd, qdd)
        ref = closed_form_2link(7.0, 5.0, 1.6, 0.7, 0.6, 1.3, 0.9, 9.81, q, qd, qdd)
        assert np.allclose(tau[:2], ref, rtol=1e-9, atol=1e-9)
        assert abs(tau[2]) < 1e-9


def test_path_coefficients_reproduce_rnea(paper):
    """τ = M s̈ + Q ṡ² + R ṡ + G equals RNEA(q, q′ṡ, q′s̈ + q″ṡ²) for random (s̈, ṡ)."""
    rob = dataclasses.replace(paper.robots[0], friction=(2.0, 1.0, 0.5))
    arm = make_arm(rob, paper.gravity)
    jp = joint_path(rob, sample_in_plane(paper.path, np.linspace(0, 1, 51)))
    dy = path_dynamics(arm, jp)
    data = arm.model.createData()
    rng = np.random.default_rng(4)
    for k in range(0, 51, 5):
        sdd, sd = rng.uniform(-20, 20), rng.uniform(0, 8)
        qd = jp.dq[k] * sd
        qdd = jp.dq[k] * sdd + jp.ddq[k] * sd**2
        ref = pin.rnea(arm.model, data, jp.q[k], qd, qdd) + np.asarray(rob.friction) * qd
        ours = dy.M[k] * sdd + dy.Q[k] * sd**2 + dy.R[k] * sd + dy.G[k]
        assert np.allclose(ours, ref, rtol=1e-10, atol=1e-9)
