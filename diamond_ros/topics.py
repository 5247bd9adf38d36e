"""Topic names of the diamond graph: the one place they are spelled (nodes, graphs, figures,
demos and launch files import them). No rclpy here.

Frame ``world`` (REP-103, z up); the mechanism lies in the world x-z plane.
"""

from __future__ import annotations

NS = '/diamond'

REFERENCE = f'{NS}/reference'                           # geometry_msgs/PoseStamped: desired tool point
REFERENCE_POINT = f'{NS}/reference_point'               # closed_chain_sim_msgs/ReferencePoint
JOINT_STATES = f'{NS}/joint_states'                     # sensor_msgs/JointState: theta2..theta5
JOINT_KINEMATICS = f'{NS}/joint_kinematics'             # closed_chain_sim_msgs/JointKinematics
TORQUE_COMMAND = f'{NS}/torque_command'                 # sensor_msgs/JointState: effort tau2, tau4 [N m]
DYNAMICS = f'{NS}/dynamics'                             # closed_chain_sim_msgs/DynamicsResult
MEASURED_POSE = f'{NS}/measured_pose'                   # geometry_msgs/PoseStamped (plant)
MEASURED_JOINT_STATES = f'{NS}/measured_joint_states'   # sensor_msgs/JointState (plant)
MEASURED_POINT = f'{NS}/measured_point'                 # closed_chain_sim_msgs/ReferencePoint (plant)
TRACKING_ERROR = f'{NS}/tracking_error'                 # geometry_msgs/Vector3Stamped [m]
APPLIED_TORQUE = f'{NS}/applied_torque'                 # sensor_msgs/JointState (plant, cycle mode): effort
#   = per actuator the applied (saturated) torque of largest magnitude over the tick from the stamp [N m]
MARKERS = f'{NS}/markers'                               # visualization_msgs/MarkerArray (visuals node)
ROBOT_DESCRIPTION = '/robot_description'                # std_msgs/String: the URDF, transient-local

#: the same names by key (``TOPICS['joint_states']``), as the nodes look them up
TOPICS = {
    'reference': REFERENCE,
    'reference_point': REFERENCE_POINT,
    'joint_states': JOINT_STATES,
    'joint_kinematics': JOINT_KINEMATICS,
    'torque_command': TORQUE_COMMAND,
    'dynamics': DYNAMICS,
    'measured_pose': MEASURED_POSE,
    'measured_joint_states': MEASURED_JOINT_STATES,
    'measured_point': MEASURED_POINT,
    'tracking_error': TRACKING_ERROR,
    'applied_torque': APPLIED_TORQUE,
    'markers': MARKERS,
    'robot_description': ROBOT_DESCRIPTION,
}
