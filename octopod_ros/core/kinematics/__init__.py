"""Octopod kinematics (Silva Rico 2009, chapter II and §3.2): frames, IK, FK, rates, bodies.

frames (rotations, module poses and Euler-rate maps) → ik (closed-form position solution) →
rates (joint rates and accelerations) → body (rotations, velocities and accelerations of every
body, the input of the dynamics); fk closes the loops for tests and drawing. Every function takes
the robot model (:func:`octopod_ros.core.model.build_model`) or its description, and arrays with an
optional leading time axis.
"""

from .body import BodyKinematics, body_kinematics, body_kinematics_from_joints
from .fk import (
    FOOT,
    HIP,
    J6,
    J9,
    J12,
    J19,
    J21,
    JOINT_POINTS,
    FiveBarFK,
    fivebar_side,
    fk_fivebar,
    fk_foot,
    fk_foot_upper,
    foot_link_R,
    joint_points,
    plane_points,
)
from .frames import (
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    Rx,
    Ry,
    Rz,
    check_module_state,
    compose_y,
    compose_z,
    euler_rate_matrix,
    euler_to_alpha,
    euler_to_omega,
    module_accel,
    module_euler,
    module_R,
    module_state,
    module_twist,
    omega_to_euler_rates,
    skew,
)
from .ik import LegIK, leg_ik, reach_margin
from .rates import GIMBAL_MARGIN, LegRates, leg_accelerations, leg_rates, leg_rates_accelerations

__all__ = [
    'FOOT', 'GIMBAL_MARGIN', 'HIP', 'J6', 'J9', 'J12', 'J19', 'J21', 'JOINT_POINTS',
    'BodyKinematics', 'FiveBarFK', 'LegIK', 'LegRates', 'ModuleAccel', 'ModuleState', 'ModuleTwist',
    'Rx', 'Ry', 'Rz', 'body_kinematics', 'body_kinematics_from_joints', 'check_module_state', 'compose_y',
    'compose_z', 'euler_rate_matrix', 'euler_to_alpha', 'euler_to_omega', 'fivebar_side', 'fk_fivebar',
    'fk_foot', 'fk_foot_upper', 'foot_link_R', 'joint_points', 'leg_accelerations', 'leg_ik', 'leg_rates',
    'leg_rates_accelerations', 'module_R', 'module_accel', 'module_euler', 'module_state', 'module_twist',
    'omega_to_euler_rates', 'plane_points', 'reach_margin', 'skew',
]
