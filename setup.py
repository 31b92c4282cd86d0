# Used by catkin_python_setup() only; do not run it directly.
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

PACKAGES = ["autocharge"] + ["autocharge." + p for p in (
    "analysis", "base", "bench", "docking", "perception", "ros", "rosserial", "sim", "testing")]

setup(**generate_distutils_setup(packages=PACKAGES, package_dir={"": "src"}))
