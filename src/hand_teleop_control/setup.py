"""catkin_python_setup() entry: installs the hand_teleop_control Python package from src/."""
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['hand_teleop_control'], package_dir={'': 'src'}))
