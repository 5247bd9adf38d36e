"""Topic names of the octopod graph: the one place they are spelled (nodes, graphs, figures,
demos and launch files import them). No rclpy here.

Frame ``world`` (REP-103, z up). Legs are ``leg1``..``leg8`` (thesis numbering).
"""

from __future__ import annotations

NS = '/octopod'
N_LEGS = 8
LEG_NAMES = tuple(f'leg{i}' for i in range(1, N_LEGS + 1))
MODULE_NAMES = ('module1', 'module2')

MODULE_POSE = {m: f'{NS}/{m}/pose' for m in MODULE_NAMES}                        # geometry_msgs/PoseStamped
MODULE_REFERENCES = f'{NS}/module_references'                                   # closed_chain_sim_msgs/BodyReferences
GAIT_PHASE = f'{NS}/gait_phase'                                                 # closed_chain_sim_msgs/GaitPhase
FOOT_TARGETS = f'{NS}/foot_targets'                                             # closed_chain_sim_msgs/FootTargets
JOINT_STATES = f'{NS}/joint_states'          # sensor_msgs/JointState: 72 joints leg<i>_theta<k>
JOINT_KINEMATICS = f'{NS}/joint_kinematics'  # closed_chain_sim_msgs/JointKinematics
TORQUE_COMMAND = f'{NS}/torque_command'      # sensor_msgs/JointState: 24 actuators, effort [N m]
DYNAMICS = f'{NS}/dynamics'                  # closed_chain_sim_msgs/DynamicsResult: F07 per leg, F12
# the simulated plant
JOINT_COMMAND = f'{NS}/joint_command'        # sensor_msgs/JointState: 24 drives' targets (controller node)
MEASURED_JOINT_STATES = f'{NS}/measured_joint_states'  # sensor_msgs/JointState: 72 joints, effort = applied
MODULE_MEASURED_POSE = {m: f'{NS}/{m}/measured_pose' for m in MODULE_NAMES}  # geometry_msgs/PoseStamped
CONTACTS = f'{NS}/contacts'                  # closed_chain_sim_msgs/FootContacts: per foot force, slip
TRACKING_ERROR = f'{NS}/tracking_error'      # geometry_msgs/Vector3Stamped: module-1 CG measured - planned [m]
MARKERS = f'{NS}/markers'                    # visualization_msgs/MarkerArray (visuals node)
ROBOT_DESCRIPTION = '/robot_description'     # std_msgs/String: the URDF, transient-local
CMD_VEL = f'{NS}/cmd_vel'                    # geometry_msgs/Twist (or TwistStamped): body velocity commands

MEASURED_POSE_TOPICS = tuple(MODULE_MEASURED_POSE[m] for m in MODULE_NAMES)

# ---- the balance controller's loop (docs/octopod-balance.md): the plant's state at t_k, published
# before the command of tick k (with the measured poses above), and the controller's answer
MODULE_MEASURED_TWIST = {m: f'{NS}/{m}/measured_twist' for m in MODULE_NAMES}  # geometry_msgs/TwistStamped, world
FEEDBACK_JOINT_STATES = f'{NS}/feedback_joint_states'  # sensor_msgs/JointState: 72 joints at t_k, before its command
CONTROL_DYNAMICS = f'{NS}/control_dynamics'  # closed_chain_sim_msgs/DynamicsResult: the controller's τ_ff and F07
# geometry_msgs/Vector3Stamped per tick: x = the plan's required mu at the tick (least friction of any
# contact-feasible distribution, pyramid cone), y = stance feet at the edge of their cone in the
# controller's QP (active friction constraints), z = the controller's status (0 ok, 1 relaxed, 2 infeasible)
CONTROL_REPORT = f'{NS}/control_report'
MEASURED_TWIST_TOPICS = tuple(MODULE_MEASURED_TWIST[m] for m in MODULE_NAMES)

#: the same names by key (``TOPICS['module1_pose']``, ``TOPICS['foot_targets']``), as the
#: nodes look them up
TOPICS = {
    **{f'{m}_pose': MODULE_POSE[m] for m in MODULE_NAMES},
    'module_references': MODULE_REFERENCES,
    'gait_phase': GAIT_PHASE,
    'foot_targets': FOOT_TARGETS,
    'joint_states': JOINT_STATES,
    'joint_kinematics': JOINT_KINEMATICS,
    'torque_command': TORQUE_COMMAND,
    'dynamics': DYNAMICS,
    'joint_command': JOINT_COMMAND,
    'measured_joint_states': MEASURED_JOINT_STATES,
    **{f'{m}_measured_pose': MODULE_MEASURED_POSE[m] for m in MODULE_NAMES},
    'contacts': CONTACTS,
    'tracking_error': TRACKING_ERROR,
    'markers': MARKERS,
    'robot_description': ROBOT_DESCRIPTION,
    'cmd_vel': CMD_VEL,
    **{f'{m}_measured_twist': MODULE_MEASURED_TWIST[m] for m in MODULE_NAMES},
    'feedback_joint_states': FEEDBACK_JOINT_STATES,
    'control_dynamics': CONTROL_DYNAMICS,
    'control_report': CONTROL_REPORT,
}
