#!/usr/bin/env bash
# Starts one arm_node by hand with the role defaults params/arm.yaml; extra arguments go after them, e.g.
#   launch_scripts/run_arm.sh -r __ns:=/arm1 --params-file params/paper_unbiased.yaml -p mode:=realtime
# (ROS arguments only: everything given is appended inside --ros-args.)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/arm_node"
if [ ! -x "$bin" ]; then
  cargo build --release -q --bin arm_node
fi
exec "$bin" --ros-args --params-file params/arm.yaml "$@"
