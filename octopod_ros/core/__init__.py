"""Octopod core (numpy only; never imports rclpy or rosbags). Spec: /work/shared/spec/octopod.md.

API summary (kinematics, issue 4). Shapes: one sample has no leading axis; N samples put time
first, e.g. feet (8, 3) | (N, 8, 3). Legs are 1..8 in messages/errors, 0..7 as array indices.

Description (params.py, spec §1.5–1.8, §8)
    OctopodParams (frozen): legs (8 × LegParams: Table 2.1 d_x..d22 + bodies b3..b7 BodyMass(m, c, I)),
        modules (2 × BodyMass), L_s=0.22, body_height=0.20, g=9.81, theta2_root=+1, theta19_root=+1,
        theta6_mode=+1, theta16_policy='thesis'|'continuous', inertia_reference='cg'|'frame_origin';
        .geom: LegArrays of (8,) arrays (d20, …), r_h (8,3), r_5, r_19, m (8,5), c (8,5,3),
        I_cg / I_origin (8,5,3,3); .r_s (2,3); .module_mass() (2,), .module_inertia() (2,3,3); .leg(i).
    default_params(**overrides), load_params(path), params_to_yaml(p, path=None), params_from_dict.
    JOINT_NAMES (72: 'leg<i>_theta<k>', leg-major, IK_ORDER inside a leg), ACTUATED_JOINT_NAMES (24,
    θ2, θ6, θ19 per leg), IK_ORDER = (theta2, theta19, theta21, theta16, theta15, theta17, theta6,
    theta12, theta9), index constants THETA2 … THETA9, ACTUATED_INDEX = (THETA2, THETA6, THETA19),
    LEG_MODULE = (0,0,0,0,1,1,1,1), MODULE_LEGS, BODY_NAMES = (b3..b7), joint_name(), joint_index().
Frames (frames.py, §1.3–1.4, §4.4)
    Rx, Ry, Rz, skew, module_R(psi, theta, phi) → (...,3,3), module_euler(R) → (...,3),
    euler_rate_matrix, euler_to_omega, euler_to_alpha, omega_to_euler_rates;
    ModuleState(x_c (...,2,3), R (...,2,3,3)), ModuleTwist(v_c, omega), ModuleAccel(a_c, alpha),
    all world axes; module_state(x_c, euler), module_twist(euler, euler_dot, v_c),
    module_accel(euler, euler_dot, euler_ddot, a_c).
IK (ik.py, §2): leg_ik(params, module_states, feet (...,8,3), *, trajectory=False, previous=None)
    → LegIK(theta (...,8,9), p, X, Z, R_c, R_12 (...,8,3,3), margin (...,8,3), c16_sign).
FK (fk.py, §2.10): fk_foot, fk_foot_upper (...,8,3); joint_points (...,8,7,3) in JOINT_POINTS order;
    plane_points; foot_link_R; fk_fivebar(params, theta6, theta19, side) → FiveBarFK; fivebar_side.
Rates (rates.py, §3.2): leg_rates(params, ik, module_twists, foot_vel) → theta_dot (...,8,9);
    leg_accelerations(params, ik, module_twists, foot_vel, module_accs, foot_acc) → theta_ddot;
    leg_rates_accelerations(...) → LegRates(theta_dot, theta_ddot).
Bodies (body.py, §4.4): body_kinematics(params, module_states, ik, module_twists, theta_dot,
    module_accs, theta_ddot) → BodyKinematics (world axes; see its docstring for every field).
"""

from .body import BodyKinematics, body_kinematics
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
from .ik import LegIK, leg_ik, wrap
from .params import (
    ACTUATED,
    ACTUATED_INDEX,
    ACTUATED_JOINT_NAMES,
    BODY_FRAMES,
    BODY_NAMES,
    IK_ORDER,
    JOINT_NAMES,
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
from .rates import LegRates, leg_accelerations, leg_rates, leg_rates_accelerations

__all__ = [
    'ACTUATED', 'ACTUATED_INDEX', 'ACTUATED_JOINT_NAMES', 'BODY_FRAMES', 'BODY_NAMES', 'FOOT', 'HIP',
    'IK_ORDER', 'J6', 'J9', 'J12', 'J19', 'J21', 'JOINT_NAMES', 'JOINT_POINTS', 'LEG_MODULE',
    'LONG_LEGS', 'MODULE_LEGS', 'THETA2', 'THETA6', 'THETA9', 'THETA12', 'THETA15', 'THETA16',
    'THETA17', 'THETA19', 'THETA21',
    'BodyKinematics', 'BodyMass', 'FiveBarFK', 'LegArrays', 'LegIK', 'LegParams', 'LegRates',
    'ModuleAccel', 'ModuleState', 'ModuleTwist', 'OctopodParams',
    'Rx', 'Ry', 'Rz', 'body_kinematics', 'check_leg', 'default_params', 'euler_rate_matrix',
    'euler_to_alpha', 'euler_to_omega', 'fivebar_side', 'fk_fivebar', 'fk_foot', 'fk_foot_upper',
    'foot_link_R', 'joint_index', 'joint_name', 'joint_points', 'leg_accelerations', 'leg_ik',
    'leg_rates', 'leg_rates_accelerations', 'load_params', 'module_R', 'module_accel',
    'module_euler', 'module_state', 'module_twist', 'omega_to_euler_rates', 'params_from_dict',
    'params_to_dict', 'params_to_yaml', 'plane_points', 'skew', 'wrap',
]

# Motion planning (issue 5, spec §5, §7): surfaces/curves from safe expressions, body paths of
# modules 1 and 2, gait scheduler, whole-run plan. See docs/decisions.md §5.
#   Surface(expr), plane, tilted_plane, paraboloid, sinusoidal_terrain, cylinder;
#   Curve(x, y, z), line, circle, helix, on_height_field; parse_expression (ast whitelist, no eval);
#   BodyPathParams → build_body_path → BodyPath.motion(t (N,)) → BodyMotion (N, 2, ...);
#   GaitParams, wave_contact, schedule, feet_motion → FootMotion (N, 8, ...);
#   WalkConfig → plan_walk → Plan (arrays (N, ...), .at(k) → PlanSample).
from .curve import Curve, circle, helix, line, on_height_field
from .expressions import parse_expression
from .gait import WAVE_ORDER, FootMotion, GaitParams, GaitSchedule, feet_motion, schedule, wave_contact
from .path import BodyMotion, BodyPath, BodyPathParams, ModuleMotion, build_body_path
from .plan import Plan, PlanSample, WalkConfig, plan_walk
from .surface import Surface, cylinder, paraboloid, plane, sinusoidal_terrain, tilted_plane

__all__ += [
    'WAVE_ORDER', 'BodyMotion', 'BodyPath', 'BodyPathParams', 'Curve', 'FootMotion', 'GaitParams',
    'GaitSchedule', 'ModuleMotion', 'Plan', 'PlanSample', 'Surface', 'WalkConfig', 'build_body_path',
    'circle', 'cylinder', 'feet_motion', 'helix', 'line', 'on_height_field', 'paraboloid',
    'parse_expression', 'plan_walk', 'plane', 'schedule', 'sinusoidal_terrain', 'tilted_plane',
    'wave_contact',
]

# Inverse dynamics (issue 6, spec §4, Q7, Q10-Q12): Newton-Euler A x = b (309 x 342 with two swing
# legs, 303 x 342 all feet down), block minimum-norm solution, whole-walk batch.
# See docs/decisions.md §6.
#   assemble(params, body_kin, stance (...,8), *, static) -> (A (...,303+3s,342), b);
#   assemble_blocks -> NEBlocks; assemble_rhs -> (b_mod (...,12), b_leg (...,8,30)); to_dense;
#   solve_min_norm(blocks, *, weights=None, refine=True) -> DynamicsSolution(tau (...,8,3),
#   F07 (...,8,3), F12 (...,3), F_T13..F_07 (...,8,6), F_12 (...,6), x (...,342), residual (...,));
#   walk_dynamics(params, plan, *, static) -> WalkDynamics; walk_dynamics_both -> (static, dynamic).
from .min_norm import DynamicsSolution, residual_norm, solve_min_norm, solve_min_norm_many  # noqa: E402
from .newton_euler import (  # noqa: E402
    SLOTS,
    NEBlocks,
    NEKinematics,
    assemble,
    assemble_blocks,
    assemble_rhs,
    free_mask,
    to_dense,
    unknown_index,
)
from .walk_dynamics import WalkDynamics, walk_dynamics, walk_dynamics_both, walk_kinematics  # noqa: E402

__all__ += [
    'SLOTS', 'DynamicsSolution', 'NEBlocks', 'NEKinematics', 'WalkDynamics', 'assemble',
    'assemble_blocks', 'assemble_rhs', 'free_mask', 'residual_norm', 'solve_min_norm',
    'solve_min_norm_many', 'to_dense', 'unknown_index', 'walk_dynamics', 'walk_dynamics_both',
    'walk_kinematics',
]
