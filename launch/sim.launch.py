"""Launch sim_node with the shipped parameters; override speed, load and recording.

    ros2 launch hunting_ros sim.launch.py
    ros2 launch hunting_ros sim.launch.py speed:=55.0 axle_load:=120000.0 record:=true
    ros2 launch hunting_ros sim.launch.py params_file:=/path/to/my_wheelset.yaml
    ros2 launch hunting_ros sim.launch.py foxglove:=true   # live view on ws://127.0.0.1:8765

Arguments left empty keep the params file's value (the file is the one source of truth).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

PACKAGE = "hunting_ros"
EXECUTABLE = "sim_node"
FOXGLOVE_PORT = 8765  # Foxglove's default port, what foxglove:=true serves on


def _true(text: str) -> bool:
    return text.lower() in ("true", "1", "yes")


# launch argument -> (parameter type, help); empty default = keep the params file's value
OVERRIDES = {
    "speed": (float, "forward speed V [m/s]"),
    "axle_load": (float, "external axle load W_ext [N]"),
    "real_time_factor": (float, "sim s per wall s; 0 = as fast as possible"),
    "record": (_true, "record an MCAP bag"),
    "record_path": (str, "bag folder (empty: runs/sim_<UTC time>_<pid>)"),
    "foxglove_port": (int, "Foxglove live view on this port (0: off)"),
}


def _sim_node(context):
    overrides = {}
    for name, (cast, _) in OVERRIDES.items():
        text = LaunchConfiguration(name).perform(context)
        if text != "":
            overrides[name] = cast(text)
    if _true(LaunchConfiguration("foxglove").perform(context)):
        overrides.setdefault("foxglove_port", FOXGLOVE_PORT)
    return [Node(package=PACKAGE, executable=EXECUTABLE, name="sim_node", output="screen",
                 parameters=[LaunchConfiguration("params_file").perform(context), overrides])]


def generate_launch_description():
    """sim_node with params_file and the OVERRIDES as launch arguments."""
    default_params = os.path.join(get_package_share_directory(PACKAGE), "config",
                                  "wheelset.yaml")
    arguments = [DeclareLaunchArgument("params_file", default_value=default_params,
                                       description="ROS 2 parameter file of the wheelset")]
    arguments += [DeclareLaunchArgument(name, default_value="", description=text)
                  for name, (_, text) in OVERRIDES.items()]
    arguments.append(DeclareLaunchArgument(
        "foxglove", default_value="false",
        description=f"Foxglove live view on ws://127.0.0.1:{FOXGLOVE_PORT} (foxglove_port)"))
    return LaunchDescription([*arguments, OpaqueFunction(function=_sim_node)])
