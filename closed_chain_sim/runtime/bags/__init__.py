"""Bags: recording, replay, reading, recovery and where a bag may be written.

- :mod:`.recorder_node`: ``BagRecorderNode`` (every graph topic as delivered, the run spec beside);
- :mod:`.player_node`: ``BagPlayerNode``;
- :mod:`.bag_writer`: ``BagWriter`` (MCAP chunk by chunk, ``metadata.yaml``); :mod:`.bag_reader`:
  ``read_bag``, ``read_serialized``, ``check_bag``; :mod:`.bag_recover`: ``recover``, ``main``;
- :mod:`.bag_paths`: ``SPEC_FILE``, ``check_new_bag``, ``unfinished_reason``, ``write_spec_file``;
  :mod:`.output`: ``check_output``, ``prepare_output``, ``bag_files``, ``OutputPathError``;
- :mod:`.bag_arrays`, :mod:`.bag_markers`: a bag's messages as arrays and its markers as frames.
"""

__all__ = ['bag_arrays', 'bag_markers', 'bag_paths', 'bag_reader', 'bag_recover', 'bag_writer', 'output',
           'player_node', 'recorder_node']
