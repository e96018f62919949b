"""Control core of the bare-hand UR5 teleoperation system (pure logic modules and ROS adapters)."""
