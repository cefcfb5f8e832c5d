# Installs the ROS-free core library of agv_bringup (catkin_python_setup); never run by hand.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["agv_bringup"], package_dir={"": "src"}))
