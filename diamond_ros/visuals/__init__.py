"""The diamond robot seen, all in one place: the URDF generator (``urdf``), marker geometry
(``markers``), the visuals node (``node``: ``/robot_description`` and one MarkerArray a tick), the
animation of a bag (``animation``) and the figures drawn from bags (``figures``). ``urdf`` and
``markers`` are numpy only (no rclpy, no rosbags; tested); nothing is imported here."""
