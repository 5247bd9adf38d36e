"""Diamond robot core (numpy/scipy only; never imports rclpy or rosbags).

Public surface, one module per spec section: params (§1.5), kinematics (§2–3), trajectory (§5.1),
simulate/control (§5.3, Q6). DYNAMICS ENGINEER: append the exports of ``dynamics.py`` (spec §4) in
the marked block below and to ``__all__`` (keep it sorted); nothing else here needs changing.
"""

from .control import ComputedTorque, JointPD

# --- dynamics exports (diamond_ros/core/dynamics.py, added by the dynamics engineer) ---------
from .dynamics import (
    DynamicsTerms,
    LumpedInertia,
    actuated_jacobian,
    dynamics_terms,
    forward_dynamics,
    gravity,
    inverse_dynamics,
    kinetic_energy,
    lumped_inertia,
    mass_matrix,
    potential_energy,
    velocity_term,
)
from .dynamics_thesis import BODIES, ThesisTerms, inverse_dynamics_thesis, thesis_model, thesis_terms
from .kinematics import (
    DiamondIK,
    JointTrajectory,
    check_configuration,
    forward_kinematics,
    ik_acceleration,
    ik_acceleration_thesis,
    ik_position,
    ik_velocity,
    ik_velocity_thesis,
    inverse_kinematics,
    joint_points,
    reach_slack,
    singularity_margins,
    unwrap_along_time,
    wrap_angle,
)
from .params import ACTUATED_JOINT_NAMES, APPENDIX_B, JOINT_NAMES, DiamondParams, params_from_dict
from .simulate import SimResult, TorqueTable, feedforward, simulate, step
from .trajectory import (
    DIRECTIONS,
    TRAJECTORY_SETS,
    ReferencePoint,
    SemiEllipse,
    TrajectoryMargins,
    TrajectorySet,
    semi_ellipse,
    trajectory_set,
    validate_trajectory,
)

# --- end dynamics exports --------------------------------------------------------------------

__all__ = [
    'ACTUATED_JOINT_NAMES',
    'APPENDIX_B',
    'BODIES',
    'DIRECTIONS',
    'JOINT_NAMES',
    'TRAJECTORY_SETS',
    'ComputedTorque',
    'DiamondIK',
    'DiamondParams',
    'DynamicsTerms',
    'JointPD',
    'JointTrajectory',
    'LumpedInertia',
    'ReferencePoint',
    'SemiEllipse',
    'SimResult',
    'ThesisTerms',
    'TorqueTable',
    'TrajectoryMargins',
    'TrajectorySet',
    'actuated_jacobian',
    'check_configuration',
    'dynamics_terms',
    'feedforward',
    'forward_dynamics',
    'forward_kinematics',
    'gravity',
    'ik_acceleration',
    'ik_acceleration_thesis',
    'ik_position',
    'ik_velocity',
    'ik_velocity_thesis',
    'inverse_dynamics',
    'inverse_dynamics_thesis',
    'inverse_kinematics',
    'joint_points',
    'kinetic_energy',
    'lumped_inertia',
    'mass_matrix',
    'params_from_dict',
    'potential_energy',
    'reach_slack',
    'semi_ellipse',
    'simulate',
    'singularity_margins',
    'step',
    'thesis_model',
    'thesis_terms',
    'trajectory_set',
    'unwrap_along_time',
    'validate_trajectory',
    'velocity_term',
    'wrap_angle',
]
