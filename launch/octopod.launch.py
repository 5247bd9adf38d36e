"""``ros2 launch closed_chain_sim octopod.launch.py [duration:=10.0] [surface:='z - 0.05*sin(2*x)']
[curve:=circle] [mode:=static] ...`` (a full ROS 2 install; ``ros2 launch ... --show-args`` lists
every argument; a curve of three expressions is a YAML list: ``curve:="[gamma, 0.1*gamma, 0]"``).

Starts the octopod graph of ``run_graph octopod`` for the same arguments (trajectory + gait ->
IK -> dynamics; ``graph:=kinematics`` without dynamics), the sim clock and the bag recorder,
every node with ``config/octopod_params.yaml`` under the graph's values
(closed_chain_sim.runtime.graph.launch_support). Without ROS launch: ``run_graph octopod``.
"""

from pathlib import Path
from typing import Any

from closed_chain_sim.runtime.graph.launch_support import generate_launch_description as robot_launch_description


def generate_launch_description() -> Any:  # a launch.LaunchDescription
    """The octopod walk for the launch arguments."""
    return robot_launch_description('octopod', Path(__file__).resolve().parents[1])
