"""Every diamond node's parameters, declared once, without rclpy (name, type, default, bounds,
unit, help): the node modules, the graph, the run spec, ``config/diamond_params.yaml``, the
launch file and each node's ``--help`` read them here.

One parameter name has one meaning in the robot's graph: a parameter several nodes declare (the
robot description's, the trajectory's) is one :class:`ParamSpec` object shared by them.
"""

from __future__ import annotations

from closed_chain_sim.spec.nodes import MAX_BATCH, NodeDecl
from closed_chain_sim.spec.param import ParamSpec

from .core import DIRECTIONS, SHAPES
from .core.pick_place import ESTIMATORS, TIMINGS

#: the feedback on top of the feedforward torque: none (open loop), joint PD, computed torque
CONTROLLERS = ('none', 'pd', 'computed_torque')
#: how the plant holds a torque command over its tick
TORQUE_HOLDS = ('zoh', 'linear')
#: which joint states the visuals node draws: the plant's or the IK's
VISUALS_SOURCES = ('measured', 'reference')

# ---------------------------------------------------------------------- robot and trajectory
INERTIA_ABOUT = ParamSpec('inertia_about', 'cg', 'Tabulated inertias about the CG (thesis) or the pivot '
                                                 '(docs/decisions/diamond-inertia-about.md)', choices=('cg', 'pivot'))
PAYLOAD_MASS = ParamSpec('payload_mass', 0.0, 'Payload held at the tool '
                                              '(docs/decisions/diamond-payload-and-external-force.md)', unit='kg',
                         ge=0.0)
ROBOT_PARAMS = (INERTIA_ABOUT, PAYLOAD_MASS)

TRAJECTORY_SET = ParamSpec('trajectory_set', 'T2', "Semi-ellipse parameter set: 'T1' (thesis-literal) or 'T2' "
                                                   '(the names of diamond_ros.core.TRAJECTORY_SETS)')
DIRECTION = ParamSpec('direction', 'right_to_left', 'Traversal: case 1 (right_to_left) or case 2 (left_to_right)',
                      choices=DIRECTIONS)
DURATION = ParamSpec('duration', 3.0, 'Traversal time T = the sim duration of a run', unit='s', gt=0.0)
TRAJECTORY_PARAMS = (TRAJECTORY_SET, DIRECTION, DURATION)

# ---------------------------------------------------------------------- the pick-and-place cycle
#: what the trajectory node plays: the thesis' semi-ellipse or N pick-and-place cycles
MODES = ('semi_ellipse', 'cycle')
MODE = ParamSpec('mode', 'semi_ellipse', 'semi_ellipse: the thesis traversal; cycle: pick-and-place cycles on the '
                                         'working rectangle (docs/diamond-pick-and-place.md)', choices=MODES)
SHAPE = ParamSpec('shape', 'standard', 'Cycle transfer: standard (25 mm up, across, 25 mm down) or semi_ellipse '
                                       '(docs/decisions/diamond-test-cycle.md)', choices=SHAPES)
TIMING = ParamSpec('timing', 'time_optimal', 'Cycle time law: time_optimal (TOPP-RA under the limits) or quintic '
                                             '(the thesis profile at the same limits, '
                                             'docs/decisions/diamond-timing-method.md)', choices=TIMINGS)
STROKE = ParamSpec('stroke', 0.0, 'Cycle transfer length A -> B from the working rectangle\'s left corner (0: its '
                                   'width, the longest it admits)', unit='m', ge=0.0)
CYCLES = ParamSpec('cycles', 10, 'Consecutive pick-and-place cycles in one run', ge=1)
PICK_PAYLOAD = ParamSpec('pick_payload', 0.0, 'Payload m_p picked at A and placed at B each cycle (adds to m6 '
                                              'while held)', unit='kg', ge=0.0)
PAYLOAD_KNOWN = ParamSpec('payload_known', True, "The controller's model (feedforward, timing) includes m_p; else it "
                                                 'estimates it online (docs/decisions/diamond-payload-estimate.md)')
RATED_PAYLOAD = ParamSpec('rated_payload', 0.3, 'With m_p unknown: the payload the go path is timed for',
                          unit='kg', ge=0.0)
ESTIMATOR = ParamSpec('estimator', 'payload', 'With m_p unknown: payload (online mass estimate), observer '
                                              '(disturbance torque) or none', choices=ESTIMATORS)
TAU_MAX = ParamSpec('tau_max', 2.0, 'Actuator torque bound |tau2|, |tau4|: the timing and the plant\'s saturation '
                                    '(docs/decisions/diamond-torque-limit.md)', unit='N m', gt=0.0)
CYCLE_PARAMS = (MODE, SHAPE, STROKE, TIMING, CYCLES, PICK_PAYLOAD, PAYLOAD_KNOWN, RATED_PAYLOAD, ESTIMATOR, TAU_MAX)

# ---------------------------------------------------------------------- dynamics and control
CONTROLLER = ParamSpec('controller', 'none', 'Feedback on top of the feedforward: none, pd (joint PD on theta2, '
                                             'theta4) or computed_torque (task space)', choices=CONTROLLERS)
KP = ParamSpec('kp', 0.0, 'Proportional gain: N·m/rad (pd) or 1/s² (computed_torque)', ge=0.0)
KD = ParamSpec('kd', 0.0, 'Derivative gain: N·m·s/rad (pd) or 1/s (computed_torque)', ge=0.0)

# ---------------------------------------------------------------------- plant
RATE_HZ = ParamSpec('rate_hz', 100.0, 'Tick rate of the clock and the plant (the hold interval is 1/rate_hz)',
                    unit='Hz', gt=0.0)
INITIAL_OFFSET = ParamSpec('initial_offset', (0.0, 0.0), 'Start offset (x, y) from the first reference', unit='m',
                           length=2)
TORQUE_HOLD = ParamSpec('torque_hold', 'zoh', "zoh: a command is held over its tick (digital drive, needed with "
                                              "feedback); linear: interpolated to the next command (Simulink 'From "
                                              "Workspace', thesis open-loop replay)", choices=TORQUE_HOLDS)
RTOL = ParamSpec('rtol', 1e-10, 'solve_ivp relative tolerance per tick', gt=0.0)
ATOL = ParamSpec('atol', 1e-12, 'solve_ivp absolute tolerance per tick', gt=0.0)

# ---------------------------------------------------------------------- visuals
SOURCE = ParamSpec('source', 'measured', "Joint states drawn: 'measured' (the plant's) or 'reference' (the IK's, "
                                         'the kinematics graph)', choices=VISUALS_SOURCES)
TORQUES = ParamSpec('torques', True, 'Draw tau2, tau4 of /diamond/torque_command as in-plane arrows (needs the '
                                     'dynamics node)')
TORQUE_SCALE = ParamSpec('torque_scale', 0.5, 'Arrow length per torque', unit='m/(N m)', gt=0.0)
TRACE_POINTS = ParamSpec('trace_points', 2000, 'Tool-point trace: the last points kept', ge=2)
STATIC_PERIOD = ParamSpec('static_period', 1.0, 'Sim-time period of re-sending the planned path', unit='s', gt=0.0)

# ---------------------------------------------------------------------- the nodes
TRAJECTORY = NodeDecl('diamond_trajectory', 'diamond_ros.nodes.trajectory_node:DiamondTrajectoryNode',
                      (*TRAJECTORY_PARAMS, *ROBOT_PARAMS, *CYCLE_PARAMS, RATE_HZ),
                      'The quintic semi-ellipse (García Gálvez 2008, §5.2.1) or the pick-and-place cycles: the '
                      'reference at every tick')
IK = NodeDecl('diamond_ik', 'diamond_ros.nodes.ik_node:DiamondIKNode', ROBOT_PARAMS,
              'Reference point -> joint angles, rates, accelerations (§3.3)')
DYNAMICS = NodeDecl('diamond_dynamics', 'diamond_ros.nodes.dynamics_node:DiamondDynamicsNode',
                    (*ROBOT_PARAMS, CONTROLLER, KP, KD, *CYCLE_PARAMS, RATE_HZ),
                    'Feedforward actuator torques of the reference (T4.149), plus feedback with a controller')
PLANT = NodeDecl('diamond_plant', 'diamond_ros.nodes.plant_node:DiamondPlantNode',
                 (*ROBOT_PARAMS, RATE_HZ, INITIAL_OFFSET, TORQUE_HOLD, RTOL, ATOL, *CYCLE_PARAMS),
                 'Integrates the forward dynamics under the torque commands (§5.3)')
VISUALS = NodeDecl('diamond_visuals', 'diamond_ros.visuals.node:DiamondVisualsNode',
                   (*ROBOT_PARAMS, *TRAJECTORY_PARAMS, SOURCE, TORQUES, TORQUE_SCALE, TRACE_POINTS, STATIC_PERIOD,
                    MAX_BATCH), '/robot_description and /diamond/markers (one MarkerArray per tick)')
NODES = (TRAJECTORY, IK, DYNAMICS, PLANT, VISUALS)
