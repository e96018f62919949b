"""Bullet (pybullet) simulator of the UR5 + Robotiq 3F cell that serves the real controllers' TCP protocols."""
