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
tag=paper_experiment
. "$root/launch_scripts/lib/experiment.sh"

# DDS stays on this machine, on a domain of its own unless the caller chose one.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-77}"

phase "building (cargo build --release --bins)"
cargo build --release --bins -q
bin="${CARGO_TARGET_DIR:-$root/target}/release"

run_dirs=()
no_env=()
IFS=',' read -r -a run_list <<<"$runs"
for run in "${run_list[@]}"; do
  params="params/paper_${run}.yaml"
  [ -f "$params" ] || { echo "paper_experiment.sh: no parameter file $params" >&2; exit 2; }
  rdir="$out/$run"
  mkdir -p "$rdir"
  record_run "$run" "$rdir"
  team_args=(--params "$params" --mode lockstep --log-dir "$rdir/logs" --timeout 1800)
  [ -n "$duration" ] && team_args+=(--duration "$duration")
  if ! run_team "$run" "$rdir/logs/sim_bridge.log" no_env -- "${team_args[@]}"; then
    echo "paper_experiment.sh: run '$run' failed; node logs in $rdir/logs" >&2
    exit 1
  fi
  stop_recorder "$run"
  analyse_run "$run" "$rdir" "$params"
  run_dirs+=("$rdir")
done

phase "writing the report"
"$bin/coop-analyze" report --runs "$(IFS=,; echo "${run_dirs[*]}")" --out "$out"
phase "done: $out/report.md, $out/report.json (bags and plots in $out/<run>/)"
