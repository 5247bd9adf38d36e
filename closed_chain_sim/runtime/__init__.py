"""The ROS plumbing shared by both robots (rclpy, rosbags), by job; it names no robot.

- :mod:`.clock`: integer-tick sim time and the sim clock node;
- :mod:`.nodes`: the node bases (``RosNode``, ``TickedNode``, ``SimNode[Core]``,
  ``VisualsNode``), ROS parameter descriptors, stamp pairing, batching, QoS, DDS environment,
  the nodes' ``main``;
- :mod:`.bags`: the recorder and player nodes, bag writing, reading, recovery and output paths;
- :mod:`.graph`: the description of a graph (``GraphSpec``), robot graphs from node chains, the
  robot registry, launch support, ``config/*.yaml``;
- :mod:`.runner`: running a run spec or a graph to its end, and the ``run_graph`` command line;
- :mod:`.wire`: messages <-> arrays, the type store, markers.

The sub-packages import nothing on their own: import what you use from its module
(``from closed_chain_sim.runtime.graph.registry import robot``), so a module without rclpy stays
importable without it.
"""

__all__ = ['bags', 'clock', 'graph', 'nodes', 'runner', 'wire']
