#!/usr/bin/env bash
# Starts one object_trajectory_node by hand with the role defaults params/object_trajectory.yaml; extra arguments go after them, e.g.
#   launch_scripts/run_object_trajectory.sh -r __ns:=/arm1 --params-file params/paper_unbiased.yaml -p mode:=realtime
# (ROS arguments only: everything given is appended inside --ros-args.)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/object_trajectory_node"
if [ ! -x "$bin" ]; then
  cargo build --release -q --bin object_trajectory_node
fi
exec "$bin" --ros-args --params-file params/object_trajectory.yaml "$@"
