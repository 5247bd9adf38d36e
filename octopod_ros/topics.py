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
MODULE_REFERENCE_POINT = {m: f'{NS}/{m}/reference_point' for m in MODULE_NAMES}  # ReferencePoint
GAIT_PHASE = f'{NS}/gait_phase'                                                 # closed_chain_sim_msgs/GaitPhase
FOOT_TARGET = {leg: f'{NS}/{leg}/foot_target' for leg in LEG_NAMES}             # ReferencePoint per leg
JOINT_STATES = f'{NS}/joint_states'          # sensor_msgs/JointState: 72 joints leg<i>_theta<k>
JOINT_KINEMATICS = f'{NS}/joint_kinematics'  # closed_chain_sim_msgs/JointKinematics
TORQUE_COMMAND = f'{NS}/torque_command'      # sensor_msgs/JointState: 24 actuators, effort [N m]
DYNAMICS = f'{NS}/dynamics'                  # closed_chain_sim_msgs/DynamicsResult: F07 per leg, F12
# the simulated plant (issue 14)
JOINT_COMMAND = f'{NS}/joint_command'        # sensor_msgs/JointState: 24 drives' targets (controller node)
MEASURED_JOINT_STATES = f'{NS}/measured_joint_states'  # sensor_msgs/JointState: 72 joints, effort = applied
MODULE_MEASURED_POSE = {m: f'{NS}/{m}/measured_pose' for m in MODULE_NAMES}  # geometry_msgs/PoseStamped
CONTACTS = f'{NS}/contacts'                  # closed_chain_sim_msgs/FootContacts: per foot force, slip
TRACKING_ERROR = f'{NS}/tracking_error'      # geometry_msgs/Vector3Stamped: module-1 CG measured - planned [m]
MARKERS = f'{NS}/markers'                    # visualization_msgs/MarkerArray (visuals node)
ROBOT_DESCRIPTION = '/robot_description'     # std_msgs/String: the URDF, transient-local

MODULE_POINT_TOPICS = tuple(MODULE_REFERENCE_POINT[m] for m in MODULE_NAMES)
FOOT_TARGET_TOPICS = tuple(FOOT_TARGET[leg] for leg in LEG_NAMES)
MEASURED_POSE_TOPICS = tuple(MODULE_MEASURED_POSE[m] for m in MODULE_NAMES)

#: the same names by key (``TOPICS['module1_pose']``, ``TOPICS['leg3_foot_target']``), as the
#: nodes look them up
TOPICS = {
    **{f'{m}_pose': MODULE_POSE[m] for m in MODULE_NAMES},
    **{f'{m}_reference_point': MODULE_REFERENCE_POINT[m] for m in MODULE_NAMES},
    'gait_phase': GAIT_PHASE,
    **{f'{leg}_foot_target': FOOT_TARGET[leg] for leg in LEG_NAMES},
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
}
