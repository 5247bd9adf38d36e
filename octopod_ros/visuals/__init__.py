"""The octopod seen, all in one place: the URDF generator (``urdf``), marker geometry
(``markers``, ``terrain``), the visuals node (``node``: ``/robot_description``, one MarkerArray a
tick, ``/tf``), the animation of a bag (``animation``), MuJoCo's own video (``video``) and the
figures drawn from bags (``figures``: the thesis figures; ``plant_figures``: the plant runs').
``urdf`` and ``markers`` are numpy only (no rclpy, no rosbags; tested); nothing is imported here."""
