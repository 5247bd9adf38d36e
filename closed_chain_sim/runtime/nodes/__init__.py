"""The bases and services of the suite's rclpy nodes.

- :mod:`.ros_node`: ``RosNode`` (rclpy's ``Node``, typed);
- :mod:`.ticked_node`: ``TickedNode`` (one callback per ``/clock`` tick or stamped input);
- :mod:`.sim_node`: ``SimNode[Core]`` (declared parameters in, one typed core, ``/diagnostics``);
- :mod:`.visuals_node`: ``VisualsNode[Core]`` (``/robot_description``, one ``MarkerArray`` a tick);
- :mod:`.ros_params`: ``declare_parameters``, ``descriptor`` (a ``ParamSpec`` on a node);
- :mod:`.diagnostics`: ``DiagnosticsReporter``; :mod:`.stamps`: ``StampCollector``,
  ``report_drop``; :mod:`.batching`: ``TickBatcher``, ``Tick``; :mod:`.qos`: ``GRAPH_QOS``,
  ``clock_qos``, ``input_qos``, ``bag_qos``;
- :mod:`.env`: ``ensure_local_dds``, ``force_local_dds`` (with ``ensure_dds_profiles``); :mod:`.node_main`: ``run_node``
  (``main()`` and ``--help`` of every node), ``StopSignals``, ``die_with_parent``.
"""

__all__ = ['batching', 'diagnostics', 'env', 'node_main', 'qos', 'ros_node', 'ros_params', 'sim_node', 'stamps',
           'ticked_node', 'visuals_node']
