"""The octopod seen: URDF generator (``urdf``), marker geometry (``markers``), animation
(``animation``). ``urdf`` and ``markers`` are numpy only (no rclpy, no rosbags; tested)."""
