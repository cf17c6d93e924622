#!/usr/bin/env bash
# Runs sim_bridge_node alone, by hand (e.g. against nodes started elsewhere, or to watch its topics):
#   launch_scripts/run_sim_bridge.sh [--params FILE] [--mode lockstep|realtime] [--duration S] [-- ROS_ARGS...]
# Defaults: params/sim_bridge.yaml, then params/paper_unbiased.yaml; ROS_DOMAIN_ID from the environment.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
params=params/paper_unbiased.yaml
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --params) params=$2; shift 2 ;;
    --mode) args+=(-p "mode:=$2"); shift 2 ;;
    --duration) args+=(-p "duration:=$2"); shift 2 ;;
    --) shift; args+=("$@"); break ;;
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# //'; exit 0 ;;
    *) echo "run_sim_bridge.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
bin=${COOP_BIN_DIR:-${CARGO_TARGET_DIR:-$root/target}/release}/sim_bridge_node
[ -x "$bin" ] || { CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target} cargo build --release -p coop_sim_bridge_node; bin=${CARGO_TARGET_DIR:-$root/target}/release/sim_bridge_node; }
exec "$bin" --ros-args --params-file params/sim_bridge.yaml --params-file "$params" "${args[@]}"
