from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

# emulator_msgs.lockstep: the client side of free-mode lockstep, beside the generated messages
setup(**generate_distutils_setup(packages=["emulator_msgs"], package_dir={"": "src"}))
