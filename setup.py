"""ament_python package hunting_ros: colcon build on ROS 2 Jazzy, or pip install (README)."""

from glob import glob

from setuptools import find_packages, setup

package_name = "hunting_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        # ros2 run looks in lib/<package>; colcon puts the console scripts there through
        # setup.cfg, a pip install needs this wrapper (it finds the venv's python)
        ("lib/" + package_name, ["resource/sim_node", "resource/replay_node"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="hunting_ros maintainers",
    maintainer_email="hunting-ros@example.org",
    description="Railway wheelset hunting simulation and analysis for ROS 2",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "hunting = hunting_ros.cli:main",
            "sim_node = hunting_ros.ros.sim_node:main",
            "replay_node = hunting_ros.ros.replay_node:main",
            "hunting_demo = hunting_ros.ros.demo:main",
        ],
    },
)
