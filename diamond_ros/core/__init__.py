"""Diamond robot core (numpy/scipy only; never imports rclpy or rosbags).

Thesis: García Gálvez, UNAM 2008. One module per part of the thesis: params (Appendix B),
ik, ik_thesis and fk (§3.3, Appendix A; ``kinematics`` names the three), dynamics and
dynamics_thesis (chapter 4), trajectory (§5.2.1), simulate and plant (§5.3, Appendix C), control
(the testbed the thesis proposes as future work, ch. 6); fast holds the single-sample float forms.
Pick and place (the thesis' purpose, ch. 1 and 5): workspace (reach, singularity map, working
rectangle), cycle (the test cycle's path), timing (time-optimal and quintic under actuator limits),
pick_place (planned cycles run closed loop with a payload).
Decisions: docs/decisions/diamond-*.md.
"""

from .control import ComputedTorque, JointPD
from .cycle import SHAPES, CyclePath, cycle_path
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
from .pick_place import TIMINGS, CyclePlan, CycleRun, PickPlaceConfig, plan_cycles, run_cycles
from .plant import step, step_fast
from .simulate import SimResult, TorqueTable, feedforward, simulate
from .timing import GridTiming, Limits, QuinticTiming, dense_check, quintic_timing, time_optimal, time_optimal_ni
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
from .workspace import Rectangle, WorkspaceMap, check_path, conditioning, working_rectangle, workspace_map

__all__ = [
    'ACTUATED_JOINT_NAMES',
    'APPENDIX_B',
    'BODIES',
    'DIRECTIONS',
    'JOINT_NAMES',
    'SHAPES',
    'TIMINGS',
    'TRAJECTORY_SETS',
    'ComputedTorque',
    'CyclePath',
    'CyclePlan',
    'CycleRun',
    'DiamondIK',
    'DiamondParams',
    'DynamicsTerms',
    'GridTiming',
    'JointPD',
    'JointTrajectory',
    'Limits',
    'LumpedInertia',
    'PickPlaceConfig',
    'QuinticTiming',
    'Rectangle',
    'ReferencePoint',
    'SemiEllipse',
    'SimResult',
    'ThesisTerms',
    'TorqueTable',
    'TrajectoryMargins',
    'TrajectorySet',
    'WorkspaceMap',
    'actuated_jacobian',
    'check_configuration',
    'check_path',
    'conditioning',
    'cycle_path',
    'dense_check',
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
    'plan_cycles',
    'potential_energy',
    'quintic_timing',
    'reach_slack',
    'run_cycles',
    'semi_ellipse',
    'simulate',
    'singularity_margins',
    'step',
    'step_fast',
    'thesis_model',
    'thesis_terms',
    'time_optimal',
    'time_optimal_ni',
    'trajectory_set',
    'unwrap_along_time',
    'validate_trajectory',
    'velocity_term',
    'working_rectangle',
    'workspace_map',
    'wrap_angle',
]
