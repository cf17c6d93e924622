#!/usr/bin/env bash
# Starts the node suite for the team a parameter file describes in one of three deployment shapes, runs it,
# and stops every process it started on exit, Ctrl-C or failure.
#
#   launch_scripts/shape_team.sh [--shape process|robot|team] [--params FILE] [--mode lockstep|realtime]
#                                [--duration S] [--log-dir DIR] [--timeout S] [--no-internal-wrench] [--markers] [--record DIR [--record-topics REGEX]]
#                                [--rt auto|off|always|batch] [--executor single|threads] [--apart NODE]... [--keep-going]
#                                [-- EXTRA_SIM_BRIDGE_ROS_ARGS...]
#
# Shapes (the nodes, names, parameters and topics are the same in all three; only the processes differ):
#   process  one process per node (what launch_scripts/team.sh starts): every message crosses DDS.
#   robot    one coop_container per robot (platformK: its arms + its base coordinator, as the paper's one
#            computer per robot), one for the object trajectory, one for the sim bridge and internal wrench:
#            arm <-> coordinator in memory, DDS between robots and to the sim.
#   team     the whole team and the sim in one coop_container: no DDS hop on the critical path
#            (every topic still on DDS for outside subscribers: recorder, rclpy, Foxglove).
# --record DIR: a rosbag2/MCAP bag of every topic in DIR, per-topic counts (published, in the bag, missing) in
# the log directory's record_summary.json. team shape: the recorder is a component of the team's container (in
# memory, every message); the other shapes: a recorder_node process over DDS, stopped after the team, its losses
# counted from every process's own publish counts (COOP_PUBLISHED_REPORT; /rosout and /parameter_events from
# sequence numbers).
# An arm goes with the platform its /armI/arm section names (`platform:`). Other options as team.sh; --rt is
# the containers' real-time policy (auto: SCHED_FIFO for sim/arm/coordinator threads in realtime mode; always: in
# lockstep too, the fastest lockstep here, it needs root or CAP_SYS_NICE; batch: lockstep nodes on SCHED_BATCH).
# --executor (containers only; default single): single = one thread steps every node of a container that runs in
# turns (rclcpp's single-threaded component container; nodes with only a blocking loop keep a thread); threads = a
# thread per node.
# --apart NODE (robot/team shapes, repeatable): NODE (an arm, a platform's base coordinator, object_trajectory,
# supervisor, internal_wrench, markers) runs as a process of its own beside the containers, e.g. to restart or
# debug it alone, or to kill it alone (a node's death in a composed team). Every process's PID is in
# LOG_DIR/NAME.pid.
# Exit code: 0 if every process exited 0, else 1 (2 for bad usage).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
me=shape_team.sh
. "$root/launch_scripts/lib/team.sh"
team_defaults
shape=process
rt=auto
executor=single
apart=" "
usage() { sed -n '2,32p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --shape) shape=${2:?--shape needs process, robot or team}; shift 2 ;;
    --rt) rt=${2:?--rt needs auto, off or always}; shift 2 ;;
    --executor) executor=${2:?--executor needs single or threads}; shift 2 ;;
    --apart) apart+="${2:?--apart needs a node name} "; shift 2 ;;
    *) team_option "$@" || { echo "shape_team.sh: unknown option '$1'" >&2; usage >&2; exit 2; }; shift "$shifted" ;;
  esac
done
team_check_mode
case "$shape" in process|robot|team) ;; *) echo "shape_team.sh: --shape must be process, robot or team, got '$shape'" >&2; exit 2 ;; esac
case "$rt" in auto|off|always|batch) ;; *) echo "shape_team.sh: --rt must be auto, off, always or batch, got '$rt'" >&2; exit 2 ;; esac
case "$executor" in single|threads) ;; *) echo "shape_team.sh: --executor must be single or threads, got '$executor'" >&2; exit 2 ;; esac
# (passed only when not the default, so a coop_container built before the option still runs the default)
exarg=(); [ "$executor" = single ] || exarg=(--executor "$executor")
team_prepare

# The `platform:` scalar of a node section (`/arm1/arm:`), or nothing.
section_platform() { # $1 file, $2 section (e.g. /arm1/arm)
  awk -v sec="$2" '
    /^[^ #]/ { s = $0; sub(/:.*$/, "", s); gsub(/"/, "", s); insec = (s == sec); next }
    insec && $0 ~ /^[ ]+platform:[ ]*[^ ]/ { v = $0; sub(/^[ ]*platform:[ ]*/, "", v); sub(/[ ]*#.*$/, "", v); gsub(/["\x27]/, "", v); print v; exit }
  ' "$1"
}
team_layout
team_binaries sim_bridge_node arm_node base_coordinator_node object_trajectory_node internal_wrench_node supervisor_node coop_container recorder_node $(markers_binaries)
team_traps

# --- nodes -> processes. node GROUP NAME KIND ROS_ARGS... : in the process shape it starts KIND's binary,
# otherwise it appends `--node KIND --ros-args ROS_ARGS --` to the container of GROUP (started by launch_groups).
groups=()
node() {
  local group=$1 name=$2 kind=$3; shift 3
  if [ "$shape" = process ]; then
    start "$name" "$bindir/${kind}_node" --ros-args "$@"
    return
  fi
  if [[ "$apart" == *" $name "* ]]; then
    # the node binaries take the real-time policy as COOP_RT (the containers as --rt)
    COOP_RT=$rt start "$name" "$bindir/${kind}_node" --ros-args "$@"
    apart=${apart/ $name / }
    return
  fi
  local var="grp_${group//[^A-Za-z0-9_]/_}"
  if ! declare -p "$var" >/dev/null 2>&1; then declare -g -a "$var=()"; groups+=("$group"); fi
  local -n g=$var
  g+=(--node "$kind" --ros-args "$@" --)
}
sim_group=sim
group_of_arm() { # arm -> its robot's group (robot shape), the team (team shape)
  if [ "$shape" = team ]; then echo team; return; fi
  local p; p=$(section_platform "$params" "/$1/arm")
  [ -n "$p" ] || p=$(section_platform "$params" "/**")
  echo "${p:-$1}"
}
[ "$shape" = team ] && sim_group=team
plat_group() { if [ "$shape" = team ]; then echo team; else echo "$1"; fi; }

team_node_args
team_record_args
if [ -n "$record" ]; then
  if [ "$shape" = team ]; then
    node team recorder recorder "${recargs[@]}"
  else
    start recorder "$bindir/recorder_node" --ros-args "${recargs[@]}"
  fi
fi

for a in $arms; do
  node "$(group_of_arm "$a")" "$a" arm -r "__ns:=/$a" $(role arm) --params-file "$params" "${common[@]}"
done
for p in $platforms; do
  node "$(plat_group "$p")" "$p" base_coordinator -r "__ns:=/$p" $(role base_coordinator) --params-file "$params" "${common[@]}"
done
# The object trajectory goes with the sim (robot shape: in the sim's container): /clock -> desired twist is then
# an in-memory hop, and the twist reaches the robots in the same DDS round as their joint states, one DDS hop
# fewer on the critical path of a step. Its step-0 twist may be published before the robots' readers are
# discovered; the sim resends step 0 (every resend_timeout) and the trajectory republishes a step on a resent
# clock tick, so that is recovered.
traj_group=$sim_group
node "$traj_group" object_trajectory object_trajectory $(role object_trajectory) --params-file "$params" "${common[@]}"
# The supervisor with the object trajectory (owner of /team/status, not the simulator: a component of any
# container; on real robots the sim's container is replaced, the supervisor stays)
node "$traj_group" supervisor supervisor "${supargs[@]}"
# --markers: the markers node beside the object trajectory (team shape: in the team's container)
if [ $markers = 1 ]; then
  team_markers_args
  node "$traj_group" markers markers "${markargs[@]}"
fi
if [ $internal = 1 ]; then
  node "$sim_group" internal_wrench internal_wrench $(role internal_wrench) --params-file "$params" "${common[@]}" \
    -p "summary_file:=$logdir/internal_wrench_summary.json"
fi
node "$sim_group" sim_bridge sim_bridge "${simargs[@]}"
if [ "$shape" = process ]; then
  sim_pid=${pids[-1]}
else
  # The sim's container last, as the sim bridge process is last in the process shape.
  for g in "${groups[@]}" ; do
    [ "$g" = "$sim_group" ] && continue
    local_var="grp_${g//[^A-Za-z0-9_]/_}"; declare -n ga=$local_var
    start "$g" "$bindir/coop_container" --rt "$rt" "${exarg[@]}" "${ga[@]}"
    unset -n ga
  done
  local_var="grp_${sim_group}"; declare -n ga=$local_var
  start "$sim_group" "$bindir/coop_container" --rt "$rt" "${exarg[@]}" "${ga[@]}"
  unset -n ga
  sim_pid=${pids[-1]}
fi
echo "shape_team.sh: shape $shape, ${#pids[@]} processes (${names[*]}; arms: $arms_list; platforms: $platforms) on ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}, mode $mode, logs in $logdir" >&2

[ -z "${apart// /}" ] || { echo "shape_team.sh: --apart names no node of this team:$apart" >&2; stop_all; exit 2; }
team_run process
