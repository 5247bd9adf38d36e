"""Every octopod node's parameters, declared once, without rclpy (name, type, default, bounds,
unit, help): the node modules, the graph, the run spec, ``config/octopod_params.yaml``, the
launch file and each node's ``--help`` read them here.

One parameter name has one meaning in the robot's graph: a parameter several nodes declare (the
walk plan's, the robot description's) is one :class:`ParamSpec` object shared by them.
"""

from __future__ import annotations

import math
from typing import Literal

from closed_chain_sim.spec.nodes import MAX_BATCH, NodeDecl
from closed_chain_sim.spec.param import ParamSpec

from .core.control.config import BalanceConfig
from .core.dynamics.contact_qp import DEFAULT_F_MIN, DEFAULT_MU, FORCE_DISTRIBUTIONS
from .core.planning.gait import FOOTHOLD_CENTERS
from .core.planning.styles import GAIT_STYLES
from .core.plant.feedback import FEEDBACKS
from .core.plant.settings import TARGETS

#: the dynamics modes: Newton–Euler with the inertial wrenches, or the static equilibrium (§3.1.1)
MODES = ('static', 'dynamic')
#: built-in tracking curves (parameter ``curve`` = one name): 'line', the thesis' 3 m line
#: (Silva Rico 2009, §4.4), γ its arc length; 'circle' of radius 1.5 m, γ its angle
CURVE_NAMES = ('line', 'circle')
#: where the plant's drive targets come from: the IK of the plan, the controller node's targets
#: (τ_ff from the dynamics node), or the controller node's whole command (τ_ff, q*, q̇*)
DRIVE_TARGETS = ('joint_states', 'joint_command', 'controller')
#: the controller node's laws: the whole-body balance controller, or joint targets (with a feedback)
CONTROL_LAWS = ('balance', 'joint_targets')
#: what the visuals node draws: the plan (poses, IK, computed F07) or the plant's measured state
VISUALS_SOURCES = ('plan', 'measured')

# ---------------------------------------------------------------------- the walk plan (ch. IV)
SURFACE = ParamSpec('surface', 'z', "Walking surface F(x, y, z) = 0 as an expression, e.g. 'z - 0.05*sin(2*x)' "
                                    "('z': the plane z = 0)")
CURVE: ParamSpec[tuple[str, ...]] = ParamSpec(
    'curve', ('line',), "Tracked curve: one built-in name ('line': the thesis 3 m line, 'circle') or three "
                        'expressions [x, y, z] in gamma')
GAMMA_F = ParamSpec('gamma_f', 3.0, 'End value of the curve parameter gamma (starts at 0)', gt=0.0)
DURATION = ParamSpec('duration', 40.0, 'Walk duration t_f = the sim duration of a run, a whole number of ticks',
                     unit='s', gt=0.0)
BODY_HEIGHT = ParamSpec('body_height', 0.2, 'CG height above the surface along the normal', unit='m', gt=0.0)
L_S = ParamSpec('L_s', 0.22, 'CG <-> spherical joint distance (the plan and the robot description)', unit='m',
                gt=0.0)
RATE_HZ = ParamSpec('rate_hz', 100.0, 'Tick rate of the clock and the plan', unit='Hz', gt=0.0)
GAIT_STYLE = ParamSpec('gait_style', 'thesis', "Gait style: 'thesis' (Silva Rico 2009: its swing pairs, footholds, "
                                              "parabolic swing and quintic time law) or 'balanced' (the same path, "
                                              'time and stride needing little friction, docs/octopod-balance.md)',
                       choices=GAIT_STYLES)
PLAN_PARAMS = (SURFACE, CURVE, GAMMA_F, DURATION, BODY_HEIGHT, L_S, RATE_HZ, GAIT_STYLE)

# ---------------------------------------------------------------------- the wave gait
STRIDE = ParamSpec('stride', 0.10, 'Body arc length per step (shrunk to a whole number of steps)', unit='m', gt=0.0)
H_SW = ParamSpec('h_sw', 0.04, "Swing apex height above the chord (gait_style balanced: its own 0.025 m unless "
                                'set to another value than 0.04)', unit='m', ge=0.0)
BETA = ParamSpec('beta', 0.0, 'Tilt of the swing plane about the chord', unit='rad', gt=-math.pi / 2,
                 lt=math.pi / 2, constraint='|beta| < pi/2')
FOOT_CENTER = ParamSpec('foot_center', '', "Where the foothold pattern is centred: '' the gait style's, module (below "
                                            "the CG along the surface normal) or gravity (below it along gravity; "
                                            'docs/decisions/terrain-curved-walks.md)', choices=('', *FOOTHOLD_CENTERS))
GAIT_PARAMS = (STRIDE, H_SW, BETA, FOOT_CENTER)

# ---------------------------------------------------------------------- driven by velocity commands
#: where the module-1 curve comes from: the planned walk (curve, gamma_f, duration) or the body
#: velocity commands on /octopod/cmd_vel, integrated online on the surface (docs/live.md)
DRIVES = ('plan', 'cmdvel')
DRIVE = ParamSpec('drive', 'plan', "plan: walk the curve in the duration; cmdvel: integrate the body velocity commands "
                                   "of /octopod/cmd_vel online (the trajectory node also schedules the gait)",
                  choices=DRIVES)
TWIST_STAMPED = ParamSpec('twist_stamped', False, 'cmdvel: the commands are geometry_msgs/TwistStamped (false: Twist)')
MAX_SPEED = ParamSpec('max_speed', (0.15, 0.10, 0.30), 'cmdvel: speed limits of (vx, vy, wz); faster commands are '
                                                        'clamped', unit='m/s, m/s, rad/s', gt=0.0, length=3)
MAX_ACCEL = ParamSpec('max_accel', (0.10, 0.10, 0.20), 'cmdvel: acceleration limits of (vx, vy, wz)',
                      unit='m/s2, m/s2, rad/s2', gt=0.0, length=3)
MAX_JERK = ParamSpec('max_jerk', (0.50, 0.50, 1.00), 'cmdvel: jerk limits of (vx, vy, wz)',
                     unit='m/s3, m/s3, rad/s3', gt=0.0, length=3)
COMMAND_TIMEOUT = ParamSpec('command_timeout', 0.0, 'cmdvel: a non-zero command falls back to zero this long after '
                                                    'its stamp (0: held until the next command)', unit='s', ge=0.0)
COMMANDS = ParamSpec('commands', '', 'cmdvel: replay the commands of this bag (its /octopod/body_command) instead of '
                                     'listening to /octopod/cmd_vel', )
DRIVE_PARAMS = (DRIVE, TWIST_STAMPED, MAX_SPEED, MAX_ACCEL, MAX_JERK, COMMAND_TIMEOUT, COMMANDS)

# ---------------------------------------------------------------------- the robot description
ROBOT_DESCRIPTION = ParamSpec('robot_description', '', 'Robot description YAML (load_params); empty: '
                                                       'default_params()')
ROBOT_PARAMS = (L_S, ROBOT_DESCRIPTION)

# ---------------------------------------------------------------------- dynamics (ch. III)
MODE = ParamSpec('mode', 'dynamic', 'dynamic (inertial wrenches) or static (thesis section 3.1.1)', choices=MODES)
FORCE_DISTRIBUTION = ParamSpec('force_distribution', 'min_norm', 'min_norm (the thesis, eq. 3.68) or contact_qp '
                                                                 '(minimum norm with unilateral contact and friction)',
                               choices=FORCE_DISTRIBUTIONS)
MU = ParamSpec('mu', DEFAULT_MU, 'Friction coefficient of the stance feet (contact_qp; checked for min_norm)', gt=0.0)
F_MIN = ParamSpec('f_min', DEFAULT_F_MIN, 'Minimum normal force of a stance foot', unit='N', ge=0.0)

# ---------------------------------------------------------------------- controller and plant
FEEDBACK = ParamSpec('feedback', 'swing_pose', 'swing_pose: swing legs re-solved at the measured module poses '
                                               '(feet land on the planned footholds); none: the plan',
                     choices=FEEDBACKS)
INTERNAL_RATE_HZ = ParamSpec('internal_rate_hz', 1000.0, 'MuJoCo step and drive PD rate; a whole number of steps '
                                                         'per tick', unit='Hz', gt=0.0)
KP = ParamSpec('kp', (200.0, 200.0, 200.0), 'Drive position gains of theta2, theta6, theta19', unit='N m/rad',
               ge=0.0, length=3)
KD = ParamSpec('kd', (5.0, 5.0, 5.0), 'Drive velocity gains of theta2, theta6, theta19', unit='N m s/rad', ge=0.0,
               length=3)
FEEDFORWARD = ParamSpec('feedforward', True, 'Apply the commanded torque tau_ff (false: PD only)')
TARGET: ParamSpec[Literal['linear', 'hold']] = ParamSpec(
    'target', 'linear', 'PD target between two commands: linear (q* + qd* (t - t_k)) or hold (q*)', choices=TARGETS)
DRIVE_TARGET = ParamSpec('drive_targets', 'joint_states', 'Where q*, qd* come from: joint_states (the IK of the '
                                                          'plan), joint_command (the controller node; tau_ff of the '
                                                          'dynamics) or controller (tau_ff, q*, qd* of the controller '
                                                          'node, which gets the measured state before each command)',
                         choices=DRIVE_TARGETS)
FRICTION = ParamSpec('friction', DEFAULT_MU, 'Foot-ground Coulomb friction coefficient (default: the contact QP mu)',
                     ge=0.0)
IMPRATIO = ParamSpec('impratio', 10.0, 'Frictional / normal constraint impedance ratio (elliptic cone)', ge=1.0)
NOSLIP_ITERATIONS = ParamSpec('noslip_iterations', 2, "Iterations of MuJoCo's no-slip post-solver (0: off)", ge=0)
EFFORT_LIMIT = ParamSpec('effort_limit', 0.0, 'Drive torque limit |tau| (0: unlimited)', unit='N m', ge=0.0)
# a run ends as fell / left the workspace (octopod_ros.core.plant.outcome, docs/decisions/octopod-plant-outcomes.md)
FALL_TILT = ParamSpec('fall_tilt', 0.6, 'The robot fell: a module rolled or pitched this far from its planned frame',
                      unit='rad', gt=0.0)
FALL_DROP = ParamSpec('fall_drop', 0.1, 'The robot fell: a module CG this far below its planned height', unit='m',
                      gt=0.0)
FALL_MIN_FEET = ParamSpec('fall_min_feet', 3, 'The robot fell: fewer feet than this in contact for --fall-time',
                          ge=0, le=8)
FALL_TIME = ParamSpec('fall_time', 0.2, 'How long too few feet in contact make a fall', unit='s', gt=0.0)
WORKSPACE_OFFSET = ParamSpec('workspace_offset', 1.0, 'The robot left the workspace: module 1 this far from its '
                                                      'planned position (horizontally)', unit='m', gt=0.0)
OUTCOME_PARAMS = (FALL_TILT, FALL_DROP, FALL_MIN_FEET, FALL_TIME, WORKSPACE_OFFSET)
PLANT_PARAMS = (INTERNAL_RATE_HZ, KP, KD, FEEDFORWARD, TARGET, DRIVE_TARGET, FRICTION, IMPRATIO, NOSLIP_ITERATIONS,
                EFFORT_LIMIT, *OUTCOME_PARAMS)

# ---------------------------------------------------------------------- the balance controller
_BALANCE = BalanceConfig()
CONTROL_LAW = ParamSpec('law', 'joint_targets', "balance: the whole-body balance controller (tau_ff, q*, qd* on "
                                                "/octopod/joint_command); joint_targets: the drives' joint targets "
                                                '(with feedback)', choices=CONTROL_LAWS)
BODY_KP = ParamSpec('body_kp', _BALANCE.kp_x, 'Balance controller: stiffness of its task PD (module-1 CG, both module '
                                              'orientations, the swing feet)', unit='1/s^2', ge=0.0, le=1e5)
BODY_KD = ParamSpec('body_kd', _BALANCE.kd_x, 'Balance controller: damping of its task PD', unit='1/s', ge=0.0,
                    le=1e3)
TAU_MAX = ParamSpec('tau_max', 0.0, 'Balance controller: |tau| limit of the 24 drives in its QP (0: none)',
                    unit='N m', ge=0.0)
CTRL_MU = ParamSpec('ctrl_mu', _BALANCE.mu, 'Balance controller: the ground friction it assumes (the plant has '
                                            '--friction)', gt=0.0, le=10.0)
CTRL_MARGIN = ParamSpec('ctrl_margin', _BALANCE.margin, "Balance controller: its QP's cones use margin * ctrl_mu",
                        gt=0.0, le=1.0)
BALANCE_PARAMS = (BODY_KP, BODY_KD, TAU_MAX, CTRL_MU, CTRL_MARGIN)

# ---------------------------------------------------------------------- plant disturbances (unknown to the controller)
PUSH = ParamSpec('push', 0.0, 'Plant: impulse of a push on a module CG, along --push-direction (0: none)',
                 unit='N s', ge=0.0, le=100.0)
PUSH_DIRECTION = ParamSpec('push_direction', (0.0, 1.0, 0.0), 'Plant: direction of the push, world axes '
                                                              '(normalised; default lateral +y)', length=3,
                           ge=-1.0, le=1.0)
PUSH_AT = ParamSpec('push_at', 10.0, 'Plant: when the push starts (sim time)', unit='s', ge=0.0)
PUSH_DURATION = ParamSpec('push_duration', 0.1, 'Plant: how long the push lasts (force = impulse / duration)',
                          unit='s', gt=0.0, le=10.0)
PUSH_MODULE = ParamSpec('push_module', 1, 'Plant: the module pushed (1 or 2)', ge=1, le=2)
PAYLOAD = ParamSpec('payload', 0.0, 'Plant: a mass fixed 5 cm above module 1 CG (0: none)', unit='kg', ge=0.0,
                    le=50.0)
DISTURBANCE_PARAMS = (PUSH, PUSH_DIRECTION, PUSH_AT, PUSH_DURATION, PUSH_MODULE, PAYLOAD)

# ---------------------------------------------------------------------- terrain (docs/terrain.md)
#: where the balance controller's stance set comes from (docs/decisions/terrain-touchdown-rules.md)
TOUCHDOWNS = ('plan', 'sensed')
ROUGHNESS_AMPLITUDE = ParamSpec('roughness_amplitude', 0.0, "Plant: largest |bump| of the ground's unmodelled "
                                                            'bumps (0: none; docs/decisions/terrain-roughness.md)',
                                unit='m', ge=0.0, le=0.05)
ROUGHNESS_WAVELENGTH = ParamSpec('roughness_wavelength', 0.3, 'Plant: lattice spacing of the bumps', unit='m',
                                 ge=0.05, le=10.0)
ROUGHNESS_SEED = ParamSpec('roughness_seed', 0, 'Plant: seed of the bumps (the same seed, the same ground)', ge=0)
TERRAIN_PARAMS = (ROUGHNESS_AMPLITUDE, ROUGHNESS_WAVELENGTH, ROUGHNESS_SEED)
TOUCHDOWN = ParamSpec('touchdown', 'plan', "Balance controller: stance on the plan's gait clock (plan) or from the "
                                           "plant's contact reports of the two ticks before with the touchdown rules "
                                           '(sensed; docs/decisions/terrain-touchdown-rules.md)', choices=TOUCHDOWNS)
FRICTION_AHEAD = ParamSpec('friction_ahead', True, "Balance controller: compute the plan's required mu of the report "
                                                   'ahead in a helper process (false: in the node, the same values; '
                                                   'docs/decisions/speed-plant-tick.md)')

# ---------------------------------------------------------------------- visuals
SOURCE = ParamSpec('source', 'plan', "Robot drawn: 'plan' (planned poses, IK joint states, F07 of the dynamics) or "
                                     "'measured' (the plant's poses, joint states and contact forces; the plant "
                                     'graphs set it)', choices=VISUALS_SOURCES)
GHOST = ParamSpec('ghost', True, 'With source measured: also draw the planned feet and module CGs as faint points '
                                 '(the tracking error)')
FORCES = ParamSpec('forces', True, 'Draw the foot forces: F07 of /octopod/dynamics (source plan, needs the dynamics '
                                   'node) or the contact forces of /octopod/contacts (measured)')
FORCE_SCALE = ParamSpec('force_scale', 0.002, 'Arrow length per force', unit='m/N', gt=0.0)
JOINTS = ParamSpec('joints', False, 'Also draw the 48 joint points as spheres (the links show them; each tick 20 % '
                                    'more points in the bag)')
STATIC_PERIOD = ParamSpec('static_period', 2.0, 'Sim-time period of re-sending the path and the surface patch',
                          unit='s', gt=0.0)

# ---------------------------------------------------------------------- the nodes
TRAJECTORY = NodeDecl('octopod_trajectory', 'octopod_ros.nodes.trajectory_node:OctopodTrajectoryNode', PLAN_PARAMS,
                      'The two module CG references at every tick (Silva Rico 2009, ch. IV)')
#: the trajectory node driven by velocity commands: module references, gait phase and foot targets
#: of the online planner (no gait node in its graph)
TRAJECTORY_CMDVEL = NodeDecl('octopod_cmdvel_trajectory', 'octopod_ros.nodes.cmdvel_node:OctopodCmdVelTrajectoryNode',
                             (*PLAN_PARAMS, *GAIT_PARAMS, *DRIVE_PARAMS),
                             'Module references, gait phase and foot targets from body velocity commands')
GAIT = NodeDecl('octopod_gait', 'octopod_ros.nodes.gait_node:OctopodGaitNode', PLAN_PARAMS + GAIT_PARAMS,
                'Contact state and foot-tip targets of the wave gait at every tick')
IK = NodeDecl('octopod_ik', 'octopod_ros.nodes.ik_node:OctopodIKNode', (*ROBOT_PARAMS, MAX_BATCH),
              'Module references + foot targets -> 72 joint angles, rates, accelerations (§2.2-2.4)')
DYNAMICS = NodeDecl('octopod_dynamics', 'octopod_ros.nodes.dynamics_node:OctopodDynamicsNode',
                    (*ROBOT_PARAMS, MODE, FORCE_DISTRIBUTION, MU, F_MIN, SURFACE, MAX_BATCH),
                    'Actuator torques and reactions of the reference walk (ch. III)')
CONTROLLER = NodeDecl('octopod_controller', 'octopod_ros.nodes.controller_node:OctopodControllerNode',
                      (ROBOT_DESCRIPTION, *PLAN_PARAMS, *GAIT_PARAMS, CONTROL_LAW, FEEDBACK, *BALANCE_PARAMS,
                       TOUCHDOWN, FRICTION_AHEAD),
                      "The drives' command: the whole-body balance controller, or joint targets with body-pose "
                      'feedback')
PLANT = NodeDecl('octopod_plant', 'octopod_ros.nodes.plant_node:OctopodPlantNode',
                 (ROBOT_DESCRIPTION, *PLAN_PARAMS, *GAIT_PARAMS, *PLANT_PARAMS, *DISTURBANCE_PARAMS,
                  *TERRAIN_PARAMS),
                 'MuJoCo executes the computed torques')
VISUALS = NodeDecl('octopod_visuals', 'octopod_ros.visuals.node:OctopodVisualsNode',
                   (*PLAN_PARAMS, ROBOT_DESCRIPTION, SOURCE, GHOST, FORCES, FORCE_SCALE, JOINTS, STATIC_PERIOD,
                    MAX_BATCH), '/robot_description, /octopod/markers (one MarkerArray per tick) and /tf')
NODES = (TRAJECTORY, GAIT, TRAJECTORY_CMDVEL, IK, DYNAMICS, CONTROLLER, PLANT, VISUALS)
