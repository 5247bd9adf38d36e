"""What goes on the wire: messages built from arrays and back, the type store, markers.

- :mod:`.messages`: ``header``, ``joint_state``, ``pose_stamped``, ``vector3_stamped``,
  ``float64_seq``, ``float64_array``;
- :mod:`.convert`: ``rclpy_type``, ``serialize``, ``cdr_stamp_reader``; :mod:`.typestore`:
  ``suite_typestore``;
- :mod:`.markers`: ``MarkerSet``, ``vertex_colors``, ``marker_array_cdr``;
- :mod:`.cdr_plan`, :mod:`.cdr_writer`, :mod:`.cdr_reader`: CDR layouts from the type store, a writer
  taking numpy rows for point lists, a reader of a few fields in place.
"""

__all__ = ['cdr_plan', 'cdr_reader', 'cdr_writer', 'convert', 'markers', 'messages', 'typestore']
