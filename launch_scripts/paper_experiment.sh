#!/usr/bin/env bash
# The paper's experiment (section IV), end to end: builds the suite, runs both runs (unbiased,
# 5 degree bias on grasp 4) in each world profile through the real node suite in lockstep, each run on
# its own ROS domain and several side by side, records each run as a rosbag2/MCAP bag (every message,
# counted; with the team drawn on /team/markers: team.sh --markers), analyses each, and writes report.md +
# report.json beside bags and plots.
#
#   launch_scripts/paper_experiment.sh [--out DIR] [--duration S] [--runs unbiased,biased]
#                                      [--profiles ideal,hardware] [--seeds N] [--[no-]sensitivity]
#                                      [--shape team|robot|process] [--jobs J] [--sequential]
#
# --profiles (default ideal,hardware): every run of --runs in every profile. ideal = the sim bridge's
# world_file of params/paper_<run>.yaml (params/world_paper.yaml), in $out/<run>, run name <run>;
# hardware = params/world_paper_hardware.yaml (steered wheels, the JR3 sensor chain, seated grasps; the
# sim bridge gets -p world_file:=..., the analysis --world-file), in $out/<run>_hardware, run name
# <run>_hardware (seed 1, the world file's).
# --seeds N (default 5; hardware profile and run unbiased only): the hardware profile's unbiased run
# again for each seed S = 2..N (the sim bridge's -p world.seed:=S: sensor noise and seated grasps), run
# unbiased_hardware_seedS; --seeds 1: none. The report gives sigma(f1), sigma(f4) over the seeds.
# --sensitivity (default; --no-sensitivity: off; hardware profile and run unbiased only): the hardware
# profile's unbiased run (seed 1) with one imperfection switched back to ideal, for each of wheels, jr3,
# seating, jaw (-p "world.ideal:=[<part>]"), run unbiased_hardware_ideal_<part>; the report's Sensitivity table.
# Each run's analysis is told its seed and ideal parts (coop-analyze --world-seed, --world-ideal).
# --shape (default team: the whole team and the sim in one container, the recorder a component of it,
# in memory): robot = one container per robot, process = one process per node (the recorder then a
# process over DDS). Lockstep results are bit-identical in every shape.
# --jobs J (default: the number of CPUs, nproc): at most J runs at a time; --sequential = --jobs 1. Run
# k (0-based, in the order: ideal runs, hardware runs, seed runs, sensitivity runs) is on ROS domain
# ROS_DOMAIN_ID+k (default ROS_DOMAIN_ID 77), whatever runs beside it.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

out="out/paper_$(date +%Y%m%d_%H%M%S)"
duration=""
runs="unbiased,biased"
profiles="ideal,hardware"
shape=team
jobs=""
seeds=5
sensitivity=1
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --profiles) profiles="$2"; shift 2 ;;
    --shape) shape="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --sensitivity) sensitivity=1; shift ;;
    --no-sensitivity) sensitivity=0; shift ;;
    --jobs) jobs="$2"; shift 2 ;;
    --sequential) jobs=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "paper_experiment.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$shape" in team|robot|process) ;; *) echo "paper_experiment.sh: --shape must be team, robot or process, got '$shape'" >&2; exit 2 ;; esac
[ -n "$jobs" ] || jobs=$(nproc 2>/dev/null || echo 1)
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "paper_experiment.sh: --jobs takes a positive integer, got '$jobs'" >&2; exit 2; }
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "paper_experiment.sh: --seeds takes a positive integer, got '$seeds'" >&2; exit 2; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
tag=paper_experiment
. "$root/launch_scripts/lib/experiment.sh"

# DDS stays on this machine, on domains of its own unless the caller chose one.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
domain0="${ROS_DOMAIN_ID:-77}"

# The world file of each profile; the ideal profile keeps the params file's own (none given here).
hardware_world=params/world_paper_hardware.yaml
IFS=',' read -r -a run_names <<<"$runs"
IFS=',' read -r -a profile_list <<<"$profiles"
[ ${#profile_list[@]} -gt 0 ] || { echo "paper_experiment.sh: --profiles is empty" >&2; exit 2; }
seen=" "
for p in "${profile_list[@]}"; do
  case "$seen" in *" $p "*) echo "paper_experiment.sh: profile '$p' twice in --profiles" >&2; exit 2 ;; esac
  seen+="$p "
  case "$p" in
    ideal) ;;
    hardware) [ -f "$hardware_world" ] || { echo "paper_experiment.sh: no world file $hardware_world (profile hardware)" >&2; exit 2; } ;;
    *) echo "paper_experiment.sh: --profiles takes ideal and/or hardware, got '$p'" >&2; exit 2 ;;
  esac
done
for run in "${run_names[@]}"; do
  [ -f "params/paper_${run}.yaml" ] || { echo "paper_experiment.sh: no parameter file params/paper_${run}.yaml" >&2; exit 2; }
done
# Every run: its name (the folder under $out), its parameter file, its world file (empty: the params
# file's), its world seed (empty: the world file's) and the imperfection it switches to ideal (empty: none).
run_list=() run_params=() run_worlds=() run_dirs=() run_seeds=() run_ideal=()
add_run() { # name, params, world, seed, ideal part
  run_list+=("$1"); run_params+=("$2"); run_worlds+=("$3"); run_seeds+=("$4"); run_ideal+=("$5")
  run_dirs+=("$out/$1")
}
for p in "${profile_list[@]}"; do
  for run in "${run_names[@]}"; do
    case "$p" in
      ideal) add_run "$run" "params/paper_${run}.yaml" "" "" "" ;;
      hardware) add_run "${run}_hardware" "params/paper_${run}.yaml" "$hardware_world" "" "" ;;
    esac
  done
done
# The hardware profile's sweeps of its unbiased run: seeds 2..N, then each imperfection off (seed 1).
case " ${profile_list[*]} " in *" hardware "*) hw=1 ;; *) hw=0 ;; esac
case " ${run_names[*]} " in *" unbiased "*) ;; *) hw=0 ;; esac
if [ $hw = 1 ]; then
  for ((s = 2; s <= seeds; s++)); do
    add_run "unbiased_hardware_seed$s" params/paper_unbiased.yaml "$hardware_world" "$s" ""
  done
  if [ $sensitivity = 1 ]; then
    for part in wheels jr3 seating jaw; do
      add_run "unbiased_hardware_ideal_$part" params/paper_unbiased.yaml "$hardware_world" "" "$part"
    done
  fi
fi

phase "building (cargo build --release --bins)"
cargo build --release --bins -q
bin="${CARGO_TARGET_DIR:-$root/target}/release"

# One run: the team with its recorder, then the analysis of its bag against its per-topic counts.
one_run() { # index
  local i=$1 run=${run_list[$1]} params=${run_params[$1]} world=${run_worlds[$1]} rdir=${run_dirs[$1]}
  local seed=${run_seeds[$1]} ideal=${run_ideal[$1]}
  mkdir -p "$rdir"
  local team_args=(--shape "$shape" --params "$params" --mode lockstep --log-dir "$rdir/logs" --timeout 1800
                   --record "$rdir/bag" --markers)
  [ -n "$duration" ] && team_args+=(--duration "$duration")
  local analyse_args=(--shape "$shape" --record-summary "$rdir/logs/record_summary.json")
  if [ -n "$world" ]; then
    team_args+=(-- -p "world_file:=$world")
    analyse_args+=(--world-file "$world" --world-seed "${seed:--1}")
    [ -n "$seed" ] && team_args+=(-p "world.seed:=$seed")
    if [ -n "$ideal" ]; then
      team_args+=(-p "world.ideal:=[$ideal]")
      analyse_args+=(--world-ideal "$ideal")
    fi
  fi
  local domain_env=(ROS_DOMAIN_ID=$((domain0 + i)))
  if ! run_team "$run" "$(sim_log "$rdir/logs" "$shape")" domain_env -- "${team_args[@]}"; then
    echo "paper_experiment.sh: run '$run' failed; node logs in $rdir/logs" >&2
    return 1
  fi
  analyse_run "$run" "$rdir" "$params" "${analyse_args[@]}"
}

# Ctrl-C / TERM: the runs are background jobs (which ignore SIGINT): stop each run's process tree
# (team.sh stops its nodes on TERM). At most $jobs runs at a time.
pids=()
kill_tree() { local c; for c in $(pgrep -P "$1" 2>/dev/null); do kill_tree "$c"; done; kill -TERM "$1" 2>/dev/null || true; }
on_stop() { trap - INT TERM; echo "paper_experiment.sh: interrupted, stopping the runs" >&2; for p in "${pids[@]}"; do kill_tree "$p"; done; wait; exit 130; }
trap on_stop INT TERM
phase "${#run_list[@]} run(s), at most $jobs at a time: ${run_list[*]}"
for i in "${!run_list[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 0.5; done
  one_run "$i" &
  pids+=($!)
done
failed=0
for p in "${pids[@]}"; do wait "$p" || failed=1; done
[ $failed = 0 ] || exit 1

phase "writing the report"
"$bin/coop-analyze" report --runs "$(IFS=,; echo "${run_dirs[*]}")" --out "$out"
phase "done: $out/report.md, $out/report.json (bags and plots in $out/<run>/: ${run_list[*]})"
