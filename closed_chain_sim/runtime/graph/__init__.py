"""The graph of a run, and the robots that describe theirs (plain Python: no rclpy).

- :mod:`.graph`: ``GraphSpec``, ``NodeSpec`` (what the runner and the launch files start);
- :mod:`.robot_graph`: ``GraphNode``, ``assemble``, ``node_values``, ``record_topics``,
  ``tick_topics``, ``latched_topics`` (a robot graph as a chain of node declarations);
- :mod:`.registry`: ``Robot``, ``robots``, ``robot``, ``register`` (the entry-point group);
- :mod:`.launch_support`: ``launch_arguments``, ``spec_from_launch``, ``launch_entries``,
  ``generate_launch_description``;
- :mod:`.config_files`: ``parameters_file_text``, ``parameters_yaml``, ``yaml_value`` (the
  ``config/<robot>_params.yaml`` files).
"""

__all__ = ['config_files', 'graph', 'launch_support', 'registry', 'robot_graph']
