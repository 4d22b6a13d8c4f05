"""Spatial building blocks: SE(3) paths, URDF arms, numeric IK, RNEA path dynamics,
the spatial panel wrench and grasp map, and a MuJoCo scene (design.md §8).

Standalone: the N-robot core plugs these in; nothing here changes the planar modules.
Named robot models need the optional extra ``pip install 'colift[robots]'``.
"""

from __future__ import annotations

from .assemble import SpatialProblemData, TorqueCoefficients, build_spatial, torque_coefficients
from .dynamics import inverse_dynamics_batch, path_dynamics_spatial
from .grasp import grasp_map_spatial, grasp_offsets
from .ik import IK_TOL, SINGULAR_TOL, JointPath3D, check_joint_limits, joint_path_spatial, solve_ik
from .mjcf import SceneModel, build_scene, urdf_for_mujoco
from .panel import PanelSpec, panel_wrench_spatial
from .path import PathSamples3D, SpatialPath, attached, sample_spatial_path
from .pose import pose_from_xyz_rpy, rotation_from_rpy, skew, xyz_rpy_from_pose
from .robot import KNOWN_MODELS, SUSPECT_LIMITS, SpatialArm, SpatialRobotSpec, load_arm, model_path
from .scenario import SpatialScenario, load_spatial_scenario, spatial_scenario_from_dict

__all__ = [
    "IK_TOL",
    "KNOWN_MODELS",
    "SINGULAR_TOL",
    "SUSPECT_LIMITS",
    "JointPath3D",
    "PanelSpec",
    "PathSamples3D",
    "SceneModel",
    "SpatialArm",
    "SpatialPath",
    "SpatialProblemData",
    "SpatialRobotSpec",
    "SpatialScenario",
    "TorqueCoefficients",
    "attached",
    "build_scene",
    "build_spatial",
    "check_joint_limits",
    "grasp_map_spatial",
    "grasp_offsets",
    "inverse_dynamics_batch",
    "joint_path_spatial",
    "load_arm",
    "load_spatial_scenario",
    "model_path",
    "panel_wrench_spatial",
    "path_dynamics_spatial",
    "pose_from_xyz_rpy",
    "rotation_from_rpy",
    "sample_spatial_path",
    "skew",
    "solve_ik",
    "spatial_scenario_from_dict",
    "torque_coefficients",
    "urdf_for_mujoco",
    "xyz_rpy_from_pose",
]
