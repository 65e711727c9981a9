"""``hunting replay RUN``: republish a recording on ROS 2 (starts replay_node)."""

from __future__ import annotations

import argparse
import sys

from .common import positive

NAME = "replay"
HELP = "republish a recording on ROS 2 (needs rclpy)"
DESCRIPTION = ("Start replay_node on a recording: original timing and QoS, payload bytes "
               "unchanged.")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The verb's flags."""
    parser.add_argument("run", help="bag folder or .mcap file")
    parser.add_argument("--rate", type=positive, default=1.0, help="speed factor (default 1)")
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    parser.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                        help="skip the first S seconds")
    parser.add_argument("--topics", default="", help="comma list of topics (default all)")
    parser.add_argument("--clock", action="store_true", help="publish /clock")
    parser.add_argument("--no-commands", action="store_true",
                        help="leave out the recorded commands (cmd/...), which would command "
                        "a live sim_node beside the replay")
    parser.add_argument("--foxglove", type=int, default=0, metavar="PORT",
                        help="serve a live view of the replay to Foxglove on this port "
                        "(ws://127.0.0.1:PORT; needs foxglove-sdk; default off)")


def run(args: argparse.Namespace) -> int:
    """Run replay_node as a child process until it ends (the CLI never imports ros/)."""
    import importlib.util
    import subprocess

    if importlib.util.find_spec("rclpy") is None:
        print("hunting replay: error: needs rclpy (the ROS 2 wheels or a ROS install)",
              file=sys.stderr)
        return 1
    ros_args = ["--ros-args", "-p", f"bag:={args.run}", "-p", f"rate:={float(args.rate)}",
                "-p", f"loop:={str(args.loop).lower()}", "-p",
                f"start_offset:={float(args.start_offset)}", "-p",
                f"publish_clock:={str(args.clock).lower()}", "-p",
                f"skip_commands:={str(args.no_commands).lower()}"]
    if args.topics:
        ros_args += ["-p", f"topics:={args.topics}"]
    if not 0 <= args.foxglove <= 65535:
        print(f"hunting replay: error: --foxglove {args.foxglove}: a port is 0-65535",
              file=sys.stderr)
        return 2
    if args.foxglove:
        ros_args += ["-p", f"foxglove_port:={args.foxglove}"]
    child = subprocess.Popen([sys.executable, "-m", "hunting_ros.ros.replay_node", *ros_args])
    try:
        return child.wait()
    except KeyboardInterrupt:  # Ctrl-C reached the child too: let it close in order
        return child.wait()
