#!/usr/bin/env bash
# Starts the whole node suite for the team a parameter file describes, runs it, and stops every process it
# started on exit, Ctrl-C or failure.
#
#   launch_scripts/team.sh [--params FILE] [--mode lockstep|realtime] [--duration S] [--log-dir DIR]
#                          [--timeout S] [--no-internal-wrench] [--markers] [--record DIR [--record-topics REGEX]] [--shape process|robot|team] [--rt auto|off|always|batch]
#                          [--executor single|threads] [--apart NODE ...] [--keep-going] [--supervisor-param NAME:=VALUE ...]
#                          [-- EXTRA_SIM_BRIDGE_ROS_ARGS...]
#
# --shape: process = one process per node; robot = one coop_container per robot, team = the whole team and the
# sim in one coop_container (launch_scripts/shape_team.sh, which runs those two; --rt goes there). Default:
# process in lockstep (every message over DDS, one node to debug or restart), team in realtime (the 1 kHz loop
# in one process, as ros2_control's controller manager: on a 2-core machine the process shape keeps 61-93 % of
# the cycles on time, the team shape 100 %; the README's "Deployment shapes").
# --rt (default auto): real-time policy; auto = SCHED_FIFO for the sim/arm/coordinator loops (and the DDS threads
# of their processes) in realtime mode; in the process shape the node binaries take it as COOP_RT.
# --executor (robot/team shapes; default single): single = one thread per container steps its nodes, threads = a
# thread per node (shape_team.sh).
# --apart NODE (robot/team shapes): that node as a process of its own beside the containers (shape_team.sh);
# every process's PID is in LOG_DIR/NAME.pid.
# --keep-going: a process that ends before the sim bridge does not stop the others (the default stops them all):
# the team's supervisor stops the team safely, as it would on robots; the exit code is still 1.
# --supervisor-param NAME:=VALUE: a parameter of the supervisor (the safe stop's limits and bounds, the start
# gate: params/supervisor.yaml), e.g. --supervisor-param internal_force_limit:=4.0; after `--`: the sim
# bridge's (the simulated hardware's).
# --record DIR: a rosbag2/MCAP bag of every topic (shape_team.sh explains where the recorder runs); per-topic
# counts in the log directory's record_summary.json.
# --markers: also the markers node (/team/markers, visualization_msgs/MarkerArray: the object, each arm's
# internal force, the desired and actual paths, the team status, for RViz, Foxglove, Lichtblick and the bag).
# The team layout comes from the file's /sim_bridge section (team.arms, team.platforms); every other node
# finds its own section (/armI/arm, /platformK/base_coordinator, /object_trajectory, /internal_wrench).
# Role defaults params/<role>.yaml are passed first when they exist, the variant file after them.
# DDS domain: ROS_DOMAIN_ID of the environment (ROS_AUTOMATIC_DISCOVERY_RANGE defaults to LOCALHOST).
# Binaries: $COOP_BIN_DIR, else ${CARGO_TARGET_DIR:-<root>/target}/release; built with
# `cargo build --release --bins` only when one is missing.
# Logs (one per node) and the run's summaries (sim_summary.json, internal_wrench_summary.json, object_trace.csv)
# go to --log-dir (default: a new directory under /tmp). Exit code: 0 if every node exited 0 (the run ends when
# the sim bridge reaches --duration, or on Ctrl-C), else 1 (2 for bad usage).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
me=team.sh
. "$root/launch_scripts/lib/team.sh"
team_defaults
usage() { sed -n '2,38p' "$0" | sed 's/^# \{0,1\}//'; }
all_args=("$@")
shape=
while [ $# -gt 0 ]; do
  case "$1" in
    --shape) shape=${2:?--shape needs process, robot or team}; shift 2 ;;
    --rt) export COOP_RT=${2:?--rt needs auto, off or always}; shift 2 ;; # containers: shape_team.sh; nodes: COOP_RT
    --executor) case "${2:-}" in single|threads) ;; *) echo "team.sh: --executor must be single or threads" >&2; exit 2 ;; esac; shift 2 ;; # containers only
    --apart) [ -n "${2:-}" ] || { echo "team.sh: --apart needs a node name" >&2; exit 2; }; apart_given=1; shift 2 ;; # containers only
    *) team_option "$@" || { echo "team.sh: unknown option '$1'" >&2; usage >&2; exit 2; }; shift "$shifted" ;;
  esac
done
team_check_mode
[ -n "$shape" ] || { [ "$mode" = realtime ] && shape=team || shape=process; }
case "$shape" in
  process) [ -z "${apart_given:-}" ] || { echo "team.sh: --apart is for the robot and team shapes (in the process shape every node is apart)" >&2; exit 2; } ;;
  robot|team) exec bash "$root/launch_scripts/shape_team.sh" --shape "$shape" "${all_args[@]}" ;;
  *) echo "team.sh: --shape must be process, robot or team, got '$shape'" >&2; exit 2 ;;
esac
team_prepare
team_layout
team_binaries sim_bridge_node arm_node base_coordinator_node object_trajectory_node internal_wrench_node supervisor_node recorder_node $(markers_binaries)
team_traps
team_node_args
team_record_args
[ -n "$record" ] && start recorder "$bindir/recorder_node" --ros-args "${recargs[@]}"

for a in $arms; do
  start "$a" "$bindir/arm_node" --ros-args -r "__ns:=/$a" $(role arm) --params-file "$params" "${common[@]}"
done
for p in $platforms; do
  start "$p" "$bindir/base_coordinator_node" --ros-args -r "__ns:=/$p" $(role base_coordinator) --params-file "$params" "${common[@]}"
done
start object_trajectory "$bindir/object_trajectory_node" --ros-args $(role object_trajectory) --params-file "$params" "${common[@]}"
start supervisor "$bindir/supervisor_node" --ros-args "${supargs[@]}"
if [ $markers = 1 ]; then
  team_markers_args
  start markers "$bindir/markers_node" --ros-args "${markargs[@]}"
fi
if [ $internal = 1 ]; then
  start internal_wrench "$bindir/internal_wrench_node" --ros-args $(role internal_wrench) --params-file "$params" "${common[@]}" \
    -p "summary_file:=$logdir/internal_wrench_summary.json"
fi
# The sim bridge last, after the others had a moment to discover each other: lockstep recovers lost
# samples by resending, but every pair of nodes that has matched before step 0 is one less to wait for.
sleep 1
start sim_bridge "$bindir/sim_bridge_node" --ros-args "${simargs[@]}"
sim_pid=${pids[-1]}
echo "team.sh: ${#pids[@]} nodes (arms: $arms_list; platforms: $platforms) on ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}, mode $mode, logs in $logdir" >&2
team_run node
