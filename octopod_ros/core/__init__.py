"""Octopod core (numpy only; never imports rclpy or rosbags). Thesis: Silva Rico, UNAM 2009.

Layout (docs/architecture.md): the description (:mod:`.params`) is validated data; :mod:`.model`
builds from it, once, every configuration-independent constant (``build_model(params)``); the
algorithms are free functions of the model and arrays of samples, in three sub-packages:

* :mod:`.kinematics` (chapter II, §3.2): frames, ik, fk, rates, body;
* :mod:`.planning` (chapter IV, Appendix B, the gait): expressions, surface, curve, path, gait, plan;
* :mod:`.dynamics` (chapter III, Appendix D): newton_euler, min_norm, walk_dynamics.

Shapes: one sample has no leading axis; N samples put time first, e.g. feet (8, 3) | (N, 8, 3).
Legs are 1..8 in messages and errors, 0..7 as array indices. Every name below is importable from
``octopod_ros.core`` directly.

Description (params.py; thesis Table 2.1, section 3.3.2; docs/decisions.md §4)
    OctopodParams (frozen): legs (8 × LegParams: Table 2.1 d_x..d22 + bodies b3..b7 BodyMass(m, c, I)),
        modules (2 × BodyMass), L_s=0.22, body_height=0.20, g=9.81, theta2_root=+1, theta19_root=+1,
        theta6_mode=+1, theta16_policy='thesis'|'continuous', inertia_reference='cg'|'frame_origin';
        .geom: LegArrays of (8,) arrays (d20, …), r_h (8,3), r_5, r_19, m (8,5), c (8,5,3),
        I_cg / I_origin (8,5,3,3); .r_s (2,3); .module_mass() (2,), .module_inertia() (2,3,3); .leg(i).
    default_params(**overrides), load_params(path), params_to_yaml(p, path=None), params_from_dict.
    JOINT_NAMES (72: 'leg<i>_theta<k>', leg-major, IK_ORDER inside a leg), ACTUATED_JOINT_NAMES (24,
    θ2, θ6, θ19 per leg), IK_ORDER, index constants THETA2 … THETA9, ACTUATED_INDEX,
    LEG_MODULE = (0,0,0,0,1,1,1,1), MODULE_LEGS, BODY_NAMES = (b3..b7), joint_name(), joint_index().
Model (model.py): build_model(params) → OctopodModel; every algorithm takes it (or the description,
    whose model it then builds on the spot).
Kinematics (kinematics/)
    frames: Rx, Ry, Rz, skew, module_R, module_euler, euler maps; ModuleState, ModuleTwist, ModuleAccel.
    ik: leg_ik(model, module_states, feet, *, trajectory=False, previous=None) → LegIK.
    fk: fk_foot, fk_foot_upper, joint_points, plane_points, foot_link_R, fk_fivebar, fivebar_side.
    rates: leg_rates, leg_accelerations, leg_rates_accelerations → LegRates(theta_dot, theta_ddot).
    body: body_kinematics(model, module_states, ik, …), body_kinematics_from_joints(model,
        module_states, theta, …) → BodyKinematics (world axes).
Planning (planning/): Surface, Curve and built-ins, parse_expression; BodyPathParams →
    build_body_path → BodyPath; GaitParams, schedule, feet_motion; WalkConfig → plan_walk → Plan.
Dynamics (dynamics/): assemble_blocks(model, body_kin, stance, *, static) → NEBlocks; assemble_rhs
    → NERhs; to_dense / assemble → DenseSystem(A, b); solve_min_norm(blocks) → DynamicsSolution;
    walk_dynamics, walk_dynamics_both → WalkDynamics / StaticAndDynamic.
"""

from .dynamics import (
    SLOTS,
    DenseSystem,
    DynamicsSolution,
    NEBlocks,
    NEKinematics,
    NERhs,
    StaticAndDynamic,
    WalkDynamics,
    assemble,
    assemble_blocks,
    assemble_rhs,
    body_residual,
    free_mask,
    residual_norm,
    solve_min_norm,
    solve_min_norm_many,
    to_dense,
    unknown_index,
    walk_dynamics,
    walk_dynamics_both,
    walk_kinematics,
)
from .kinematics import (
    FOOT,
    GIMBAL_MARGIN,
    HIP,
    J6,
    J9,
    J12,
    J19,
    J21,
    JOINT_POINTS,
    BodyKinematics,
    FiveBarFK,
    LegIK,
    LegRates,
    ModuleAccel,
    ModuleState,
    ModuleTwist,
    Rx,
    Ry,
    Rz,
    body_kinematics,
    body_kinematics_from_joints,
    check_module_state,
    euler_rate_matrix,
    euler_to_alpha,
    euler_to_omega,
    fivebar_side,
    fk_fivebar,
    fk_foot,
    fk_foot_upper,
    foot_link_R,
    joint_points,
    leg_accelerations,
    leg_ik,
    leg_rates,
    leg_rates_accelerations,
    module_accel,
    module_euler,
    module_R,
    module_state,
    module_twist,
    omega_to_euler_rates,
    plane_points,
    reach_margin,
    skew,
)
from .model import OctopodModel, as_model, build_model
from .params import (
    ACTUATED,
    ACTUATED_INDEX,
    ACTUATED_JOINT_NAMES,
    BODY_FRAMES,
    BODY_HEIGHT,
    BODY_NAMES,
    IK_ORDER,
    JOINT_NAMES,
    L_S,
    LEG_MODULE,
    LONG_LEGS,
    MODULE_LEGS,
    THETA2,
    THETA6,
    THETA9,
    THETA12,
    THETA15,
    THETA16,
    THETA17,
    THETA19,
    THETA21,
    BodyMass,
    LegArrays,
    LegParams,
    OctopodParams,
    check_leg,
    default_params,
    joint_index,
    joint_name,
    load_params,
    params_from_dict,
    params_to_dict,
    params_to_yaml,
)
from .planning import (
    WAVE_ORDER,
    BodyMotion,
    BodyPath,
    BodyPathParams,
    Curve,
    FootMotion,
    GaitParams,
    GaitSchedule,
    ModuleMotion,
    Plan,
    PlanSample,
    Surface,
    WalkConfig,
    build_body_path,
    circle,
    cylinder,
    feet_motion,
    helix,
    line,
    on_height_field,
    paraboloid,
    parse_expression,
    plan_walk,
    plane,
    schedule,
    sinusoidal_terrain,
    tilted_plane,
    wave_contact,
)
from closed_chain_sim.core.trig import wrap

__all__ = [
    # description
    'ACTUATED', 'ACTUATED_INDEX', 'ACTUATED_JOINT_NAMES', 'BODY_FRAMES', 'BODY_HEIGHT', 'BODY_NAMES', 'IK_ORDER',
    'JOINT_NAMES', 'LEG_MODULE', 'LONG_LEGS', 'L_S', 'MODULE_LEGS', 'THETA2', 'THETA6', 'THETA9', 'THETA12',
    'THETA15', 'THETA16', 'THETA17', 'THETA19', 'THETA21', 'BodyMass', 'LegArrays', 'LegParams',
    'OctopodParams', 'check_leg', 'default_params', 'joint_index', 'joint_name', 'load_params',
    'params_from_dict', 'params_to_dict', 'params_to_yaml',
    # model
    'OctopodModel', 'as_model', 'build_model',
    # kinematics
    'FOOT', 'GIMBAL_MARGIN', 'HIP', 'J6', 'J9', 'J12', 'J19', 'J21', 'JOINT_POINTS', 'BodyKinematics',
    'FiveBarFK', 'LegIK', 'LegRates', 'ModuleAccel', 'ModuleState', 'ModuleTwist', 'Rx', 'Ry', 'Rz',
    'body_kinematics', 'body_kinematics_from_joints', 'check_module_state', 'euler_rate_matrix',
    'euler_to_alpha', 'euler_to_omega', 'fivebar_side', 'fk_fivebar', 'fk_foot', 'fk_foot_upper',
    'foot_link_R', 'joint_points', 'leg_accelerations', 'leg_ik', 'leg_rates', 'leg_rates_accelerations',
    'module_R', 'module_accel', 'module_euler', 'module_state', 'module_twist', 'omega_to_euler_rates',
    'plane_points', 'reach_margin', 'skew', 'wrap',
    # planning
    'WAVE_ORDER', 'BodyMotion', 'BodyPath', 'BodyPathParams', 'Curve', 'FootMotion', 'GaitParams',
    'GaitSchedule', 'ModuleMotion', 'Plan', 'PlanSample', 'Surface', 'WalkConfig', 'build_body_path',
    'circle', 'cylinder', 'feet_motion', 'helix', 'line', 'on_height_field', 'paraboloid',
    'parse_expression', 'plan_walk', 'plane', 'schedule', 'sinusoidal_terrain', 'tilted_plane',
    'wave_contact',
    # dynamics
    'SLOTS', 'DenseSystem', 'DynamicsSolution', 'NEBlocks', 'NEKinematics', 'NERhs', 'StaticAndDynamic',
    'WalkDynamics', 'assemble', 'assemble_blocks', 'assemble_rhs', 'body_residual', 'free_mask',
    'residual_norm', 'solve_min_norm', 'solve_min_norm_many', 'to_dense', 'unknown_index', 'walk_dynamics',
    'walk_dynamics_both', 'walk_kinematics',
]
