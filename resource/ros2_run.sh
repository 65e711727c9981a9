#!/bin/sh
# `ros2 run hunting_ros NAME` on a pip install: setup.py installs this script as
# lib/hunting_ros/{sim_node,replay_node,hunting,hunting_demo}, the executables a colcon
# install puts there from setup.cfg, so both routes offer the same four. It finds the
# venv's python (prefix/bin/python3 beside prefix/lib/hunting_ros), else python3.
here=$(dirname "$0")
py="$here/../../bin/python3"
[ -x "$py" ] || py=python3
name=$(basename "$0")
case "$name" in
  sim_node|replay_node) exec "$py" -m hunting_ros.ros.entry "$name" "$@" ;;
  hunting) exec "$py" -m hunting_ros.cli "$@" ;;
  hunting_demo) exec "$py" -m hunting_ros.ros.demo "$@" ;;
esac
echo "$name: not an executable of hunting_ros" >&2
exit 2
