"""hand_teleop_console: HTTP serving of the browser operator console (no ROS import)."""
