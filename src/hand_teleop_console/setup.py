"""catkin_python_setup() entry: installs the hand_teleop_console Python package from src/."""
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['hand_teleop_console'], package_dir={'': 'src'}))
