"""``ros2 launch closed_chain_sim diamond.launch.py`` (for users with a full ROS 2 install).

Starts the diamond graph (trajectory -> IK -> dynamics -> plant), the sim clock and the recorder
on sim time.  Without ROS launch, use the project's runner: ``run_graph diamond``.
"""

from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = 'closed_chain_sim'
SIM = {'use_sim_time': True}


def generate_launch_description() -> LaunchDescription:
    """The diamond graph, recorded to output/diamond/launch_run."""
    traj = {'trajectory_set': 'T2', 'direction': 'right_to_left', 'duration': 3.0}
    return LaunchDescription([
        Node(package=PACKAGE, executable='diamond_trajectory', parameters=[SIM, traj]),
        Node(package=PACKAGE, executable='diamond_ik', parameters=[SIM]),
        Node(package=PACKAGE, executable='diamond_dynamics', parameters=[SIM]),
        Node(package=PACKAGE, executable='diamond_plant', parameters=[SIM, {'torque_hold': 'linear'}]),
        Node(package=PACKAGE, executable='bag_recorder',
             parameters=[SIM, {'output': 'output/diamond/launch_run'}]),
        Node(package=PACKAGE, executable='sim_clock', parameters=[{
            'rate_hz': 100.0, 'duration': 3.0, 'lockstep': True, 'wait_for_subscribers': 5,
            'lockstep_topics': ['/diamond/joint_states', '/diamond/measured_joint_states']}]),
    ])
