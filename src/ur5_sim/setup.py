"""catkin_python_setup() entry: installs the ur5_sim Python package from src/."""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=['ur5_sim'], package_dir={'': 'src'}))
