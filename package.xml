<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>closed_chain_sim</name>
  <version>0.1.0</version>
  <description>
    Closed-chain robot simulation node suite (ROS 2 Jazzy, Python): the octopod walker of Silva Rico
    (UNAM 2009) and the diamond pick-and-place robot of Garcia Galvez (UNAM 2008) - kinematics,
    dynamics, trajectories, a simulated plant, sim-time clock, rosbag2 recorder and player.
  </description>
  <maintainer email="maintainers@closed-chain-sim.example.org">closed_chain_sim maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- ament_python package (export below); the keys are rosdep keys of ros/rosdistro (Jazzy). -->

  <!-- ROS client library and interfaces the nodes use -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>  <!-- 3D markers of the visuals nodes -->
  <exec_depend>tf2_msgs</exec_depend>  <!-- /tf of the visuals nodes, where importable -->
  <exec_depend>closed_chain_sim_msgs</exec_depend>

  <!-- launch files (ros2 launch closed_chain_sim <robot>.launch.py) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>

  <!-- Python libraries -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-sympy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-pil</exec_depend>  <!-- Pillow: the demo's GIF animations -->
  <exec_depend>python3-mujoco-pip</exec_depend>  <!-- the octopod plant (MuJoCo) -->
  <exec_depend>python3-imageio</exec_depend>  <!-- plant-run MP4 videos (with pip's imageio-ffmpeg) -->
  <!-- daqp (the contact QP solver), mcap (the bag writer) and toppra (the diamond's time-optimal
       timing) have no rosdep key: pip install them (README) -->

  <!-- test suite: pytest, property tests, independent oracles (Pinocchio; MuJoCo is a runtime
       dependency above); the MCAP cross-reader and the URDF checker yourdfpy are pip-only
       (requirements-test.txt) -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>pinocchio</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
