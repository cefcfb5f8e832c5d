# Installs the ROS-free URDF reader of agv_description (catkin_python_setup); never run by hand.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["agv_description"], package_dir={"": "src"}))
