"""Octopod simulated plant: a MuJoCo model of the whole walker (numpy + mujoco, no rclpy).

The model is generated from the same :class:`~octopod_ros.core.OctopodParams` the IK and the
dynamics use; the ground is the plan's walking surface (a plane, a sphere or a height field, with
optional unmodelled bumps: docs/decisions/terrain-*.md); the 24 drives apply
τ = τ_ff + Kp (q* − q) + Kd (q̇* − q̇) at the internal rate. See
docs/decisions/octopod-plant-*.md for the contact, solver and drive settings and why.

    plant_ground(surface, near, region, roughness) / plan_ground(plan) -> Ground: GroundPlane,
        GroundSphere or GroundHeightField (height, normal_at, describe)  ground.py, heightfield.py
    Roughness(amplitude, wavelength, seed) -> bump_field -> BumpField   roughness.py
    PlantSettings, DriveGains                                        settings.py
    octopod_mjcf(params, ground, settings, gains) -> MJCF text       mjcf.py
    build_plant_model(params, surface, settings, gains) -> PlantModel (MjModel + indices);
        tree_state(pm, modules, theta, twist, theta_dot, accel, theta_ddot) -> qpos, qvel, qacc
                                                                     model.py
    loop_forward_dynamics(pm, qpos, qvel, tau, F07) -> qacc (loops rigid, feet free)
                                                                     consistency.py
    OctopodPlant(pm, modules, theta) / OctopodPlant.from_plan(params, plan, settings, gains);
        .step(PlantCommand(tau_ff, q_ref, qd_ref)) -> PlantSample    plant.py
    swing_pose_targets(model, measured, feet, stance, theta_plan) -> drive targets with the swing
        legs re-solved at the measured module poses (body-pose feedback)  feedback.py
    PlantRun (a recorded run as arrays), plant_metrics(run) -> figures of merit
                                                                     metrics.py
"""

from .consistency import loop_forward_dynamics, loop_jacobian
from .feedback import FEEDBACKS, SwingTargets, swing_pose_targets
from .ground import (
    DEFAULT_MARGIN,
    Ground,
    GroundPlane,
    GroundSphere,
    ground_plane,
    plan_ground,
    plant_ground,
    walk_region,
)
from .heightfield import GroundHeightField, height_field_ground
from .metrics import PULL_TOL, PlantRun, contact_losses, orientation_errors, plant_metrics, pull_ticks
from .mjcf import ACTUATED_TREE, TREE_JOINTS, ground_xml, octopod_mjcf
from .model import TREE_INDEX, PlantModel, build_plant_model, quat_wxyz, tree_state
from .plant import ModulePose, OctopodPlant, PlantCommand, PlantSample, SimulationError
from .roughness import BumpField, Roughness, bump_field
from .settings import CONES, INTEGRATORS, TARGETS, DriveGains, Payload, PlantSettings, Push

__all__ = [
    'ACTUATED_TREE',
    'CONES',
    'DEFAULT_MARGIN',
    'FEEDBACKS',
    'INTEGRATORS',
    'PULL_TOL',
    'TARGETS',
    'TREE_INDEX',
    'TREE_JOINTS',
    'BumpField',
    'DriveGains',
    'Ground',
    'GroundHeightField',
    'GroundPlane',
    'GroundSphere',
    'ModulePose',
    'OctopodPlant',
    'Payload',
    'PlantCommand',
    'PlantModel',
    'PlantRun',
    'PlantSample',
    'PlantSettings',
    'Push',
    'Roughness',
    'SimulationError',
    'SwingTargets',
    'build_plant_model',
    'bump_field',
    'contact_losses',
    'ground_plane',
    'ground_xml',
    'height_field_ground',
    'loop_forward_dynamics',
    'loop_jacobian',
    'octopod_mjcf',
    'orientation_errors',
    'plan_ground',
    'plant_ground',
    'plant_metrics',
    'pull_ticks',
    'quat_wxyz',
    'swing_pose_targets',
    'tree_state',
    'walk_region',
]
