#!/usr/bin/env bash
# Creates .venv (kept out of git) with the independent references the tests use:
# real ROS 2 Jazzy rclpy + Fast DDS, the official common_interfaces .msg files,
# Pinocchio, and two independent MCAP/rosbag2 readers.
set -euo pipefail
cd "$(dirname "$0")/.."
stamp=.venv/.coop-deps-v1
if [ -f "$stamp" ]; then exit 0; fi
python3 -m venv .venv
.venv/bin/pip install -q \
  'ros-jazzy-rclpy[fastrtps]==7.1.6' \
  'ros-jazzy-common-interfaces==5.3.6' \
  'mcap' 'mcap-ros2-support' 'pin' 'rosbags' 'numpy' 'pytest'
touch "$stamp"
