"""What goes on the wire: messages built from arrays and back, the type store, markers.

- :mod:`.messages`: ``header``, ``joint_state``, ``pose_stamped``, ``vector3_stamped``,
  ``float64_seq``, ``float64_array``;
- :mod:`.convert`: ``rclpy_type``, ``serialize``, ``cdr_stamp_reader``; :mod:`.typestore`:
  ``suite_typestore``;
- :mod:`.markers`: ``MarkerSet``, ``vertex_colors``; :mod:`.marker_cdr`: ``MarkerFields``,
  ``marker_array_cdr``.
"""

__all__ = ['convert', 'marker_cdr', 'markers', 'messages', 'typestore']
