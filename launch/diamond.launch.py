"""``ros2 launch closed_chain_sim diamond.launch.py [trajectory_set:=T1] [direction:=left_to_right]
[controller:=pd] [duration:=3.0] ...`` (a full ROS 2 install; ``ros2 launch ... --show-args``
lists every argument).

Starts the diamond graph of ``run_graph diamond`` for the same arguments (trajectory -> IK ->
dynamics -> plant; ``graph:=kinematics`` for trajectory -> IK), the sim clock and the bag
recorder, every node with ``config/diamond_params.yaml`` under the graph's values
(closed_chain_sim.runtime.graph.launch_support). Without ROS launch: ``run_graph diamond``.
"""

from pathlib import Path
from typing import Any

from closed_chain_sim.runtime.graph.launch_support import generate_launch_description as robot_launch_description


def generate_launch_description() -> Any:  # a launch.LaunchDescription
    """The diamond graph for the launch arguments."""
    return robot_launch_description('diamond', Path(__file__).resolve().parents[1])
