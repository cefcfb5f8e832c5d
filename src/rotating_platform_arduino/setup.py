# Installs the ROS-free core library of rotating_platform_arduino (catkin_python_setup); never run by hand.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["rotating_platform_arduino"], package_dir={"": "src"}))
