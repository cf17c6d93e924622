#!/usr/bin/env bash
# The paper's experiment (section IV), end to end: builds the suite, runs both runs (unbiased,
# 5 degree bias on grasp 4) through the real node suite over DDS in lockstep, records each run
# as a rosbag2/MCAP bag, analyses each, and writes report.md + report.json beside bags and plots.
#
#   launch_scripts/paper_experiment.sh [--out DIR] [--duration S] [--runs unbiased,biased]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

out="out/paper_$(date +%Y%m%d_%H%M%S)"
duration=""
runs="unbiased,biased"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "paper_experiment.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
phase() { printf '[paper_experiment %s] %s\n' "$(date +%H:%M:%S)" "$*"; }

# DDS stays on this machine, on a domain of its own unless the caller chose one.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-77}"

phase "building (cargo build --release --bins)"
cargo build --release --bins -q
bin="${CARGO_TARGET_DIR:-$root/target}/release"

recorder_pid=""
cleanup() {
  if [ -n "$recorder_pid" ] && kill -0 "$recorder_pid" 2>/dev/null; then
    kill -INT "$recorder_pid" 2>/dev/null || true
    wait "$recorder_pid" 2>/dev/null || true
  fi
}
trap cleanup EXIT INT TERM

run_dirs=()
IFS=',' read -r -a run_list <<<"$runs"
for run in "${run_list[@]}"; do
  params="params/paper_${run}.yaml"
  [ -f "$params" ] || { echo "paper_experiment.sh: no parameter file $params" >&2; exit 2; }
  rdir="$out/$run"
  mkdir -p "$rdir"
  phase "run '$run': recording to $rdir/bag"
  "$bin/recorder_node" --ros-args -p output:="$rdir/bag" -p all:=true \
    >"$rdir/recorder.log" 2>&1 &
  recorder_pid=$!
  sleep 1
  team_args=(--params "$params" --mode lockstep --log-dir "$rdir/logs" --timeout 1800)
  [ -n "$duration" ] && team_args+=(--duration "$duration")
  phase "run '$run': starting the team (launch_scripts/team.sh ${team_args[*]})"
  bash launch_scripts/team.sh "${team_args[@]}" &
  team_pid=$!
  # a progress line per simulated second, from the sim bridge's log
  seen=0
  while kill -0 "$team_pid" 2>/dev/null; do
    sleep 0.5
    if [ -f "$rdir/logs/sim_bridge.log" ]; then
      n=$(grep -c "progress:" "$rdir/logs/sim_bridge.log" || true)
      if [ "$n" -gt "$seen" ]; then
        grep "progress:" "$rdir/logs/sim_bridge.log" | sed -n "$((seen + 1)),${n}p" |
          sed "s/^.*progress: /[paper_experiment $(date +%H:%M:%S)] run '$run': /"
        seen=$n
      fi
    fi
  done
  if ! wait "$team_pid"; then
    echo "paper_experiment.sh: run '$run' failed; node logs in $rdir/logs" >&2
    exit 1
  fi
  phase "run '$run': stopping the recorder"
  kill -INT "$recorder_pid"
  wait "$recorder_pid"
  recorder_pid=""
  phase "run '$run': analysing"
  "$bin/coop-analyze" --bag "$rdir/bag" --params "$params" --run-name "$run" --out "$rdir"
  run_dirs+=("$rdir")
done

phase "writing the report"
"$bin/coop-analyze" report --runs "$(IFS=,; echo "${run_dirs[*]}")" --out "$out"
phase "done: $out/report.md, $out/report.json (bags and plots in $out/<run>/)"
