"""Every diamond node's parameters, declared once, without rclpy (name, type, default, bounds,
unit, help): the node modules, the graph, the run spec, ``config/diamond_params.yaml``, the
launch file and each node's ``--help`` read them here.

One parameter name has one meaning in the robot's graph: a parameter several nodes declare (the
robot description's, the trajectory's) is one :class:`ParamSpec` object shared by them.
"""

from __future__ import annotations

from closed_chain_sim.spec.nodes import MAX_BATCH, NodeDecl
from closed_chain_sim.spec.param import ParamSpec

from .core import DIRECTIONS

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
                      TRAJECTORY_PARAMS + ROBOT_PARAMS,
                      'The quintic semi-ellipse reference at every tick (García Gálvez 2008, §5.2.1)')
IK = NodeDecl('diamond_ik', 'diamond_ros.nodes.ik_node:DiamondIKNode', ROBOT_PARAMS,
              'Reference point -> joint angles, rates, accelerations (§3.3)')
DYNAMICS = NodeDecl('diamond_dynamics', 'diamond_ros.nodes.dynamics_node:DiamondDynamicsNode',
                    (*ROBOT_PARAMS, CONTROLLER, KP, KD),
                    'Feedforward actuator torques of the reference (T4.149), plus feedback with a controller')
PLANT = NodeDecl('diamond_plant', 'diamond_ros.nodes.plant_node:DiamondPlantNode',
                 (*ROBOT_PARAMS, RATE_HZ, INITIAL_OFFSET, TORQUE_HOLD, RTOL, ATOL),
                 'Integrates the forward dynamics under the torque commands (§5.3)')
VISUALS = NodeDecl('diamond_visuals', 'diamond_ros.visuals.node:DiamondVisualsNode',
                   (*ROBOT_PARAMS, *TRAJECTORY_PARAMS, SOURCE, TORQUES, TORQUE_SCALE, TRACE_POINTS, STATIC_PERIOD,
                    MAX_BATCH), '/robot_description and /diamond/markers (one MarkerArray per tick)')
NODES = (TRAJECTORY, IK, DYNAMICS, PLANT, VISUALS)
