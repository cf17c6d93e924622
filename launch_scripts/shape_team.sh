#!/usr/bin/env bash
# Starts the node suite for the team a parameter file describes in one of three deployment shapes, runs it,
# and stops every process it started on exit, Ctrl-C or failure.
#
#   launch_scripts/shape_team.sh [--shape process|robot|team] [--params FILE] [--mode lockstep|realtime]
#                                [--duration S] [--log-dir DIR] [--timeout S] [--no-internal-wrench]
#                                [--rt auto|off|always|batch] [--executor single|threads]
#                                [-- EXTRA_SIM_BRIDGE_ROS_ARGS...]
#
# Shapes (the nodes, names, parameters and topics are the same in all three; only the processes differ):
#   process  one process per node (what launch_scripts/team.sh starts): every message crosses DDS.
#   robot    one coop_container per robot (platformK: its arms + its base coordinator, as the paper's one
#            computer per robot), one for the object trajectory, one for the sim bridge and internal wrench:
#            arm <-> coordinator in memory, DDS between robots and to the sim.
#   team     the whole team and the sim in one coop_container: no DDS hop on the critical path
#            (every topic still on DDS for outside subscribers: recorder, rclpy, Foxglove).
# An arm goes with the platform its /armI/arm section names (`platform:`). Other options as team.sh; --rt is
# the containers' real-time policy (auto: SCHED_FIFO for sim/arm/coordinator threads in realtime mode; always: in
# lockstep too, the fastest lockstep here, it needs root or CAP_SYS_NICE; batch: lockstep nodes on SCHED_BATCH).
# --executor (containers only; default single): single = one thread steps every node of a container that runs in
# turns (rclcpp's single-threaded component container; nodes with only a blocking loop keep a thread); threads = a
# thread per node.
# Exit code: 0 if every process exited 0, else 1 (2 for bad usage).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
shape=process
params=params/paper_unbiased.yaml
mode=lockstep
duration=""
logdir=""
timeout=""
internal=1
rt=auto
executor=single
extra=()
usage() { sed -n '2,25p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --shape) shape=${2:?--shape needs process, robot or team}; shift 2 ;;
    --params) params=${2:?--params needs a file}; shift 2 ;;
    --mode) mode=${2:?--mode needs lockstep or realtime}; shift 2 ;;
    --duration) duration=${2:?--duration needs seconds}; shift 2 ;;
    --log-dir) logdir=${2:?--log-dir needs a directory}; shift 2 ;;
    --timeout) timeout=${2:?--timeout needs seconds}; shift 2 ;;
    --no-internal-wrench) internal=0; shift ;;
    --rt) rt=${2:?--rt needs auto, off or always}; shift 2 ;;
    --executor) executor=${2:?--executor needs single or threads}; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) usage; exit 0 ;;
    *) echo "shape_team.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$mode" in lockstep|realtime) ;; *) echo "shape_team.sh: --mode must be lockstep or realtime, got '$mode'" >&2; exit 2 ;; esac
case "$shape" in process|robot|team) ;; *) echo "shape_team.sh: --shape must be process, robot or team, got '$shape'" >&2; exit 2 ;; esac
case "$rt" in auto|off|always|batch) ;; *) echo "shape_team.sh: --rt must be auto, off, always or batch, got '$rt'" >&2; exit 2 ;; esac
case "$executor" in single|threads) ;; *) echo "shape_team.sh: --executor must be single or threads, got '$executor'" >&2; exit 2 ;; esac
# (passed only when not the default, so a coop_container built before the option still runs the default)
exarg=(); [ "$executor" = single ] || exarg=(--executor "$executor")
cd "$root"
[ -f "$params" ] || { echo "shape_team.sh: parameter file '$params' not found" >&2; exit 2; }
export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
if [ -z "$logdir" ]; then logdir=$(mktemp -d /tmp/coop_team.XXXXXX); fi
mkdir -p "$logdir" || exit 2
logdir=$(cd "$logdir" && pwd)

# --- the team layout: the /sim_bridge section's team.arms / team.platforms (block or dotted keys, flow lists)
team_list() { # $1 file, $2 key (arms|platforms)
  awk -v key="$2" '
    function flow(s) { sub(/^[^[]*\[/, "", s); sub(/\].*$/, "", s); gsub(/[ "\x27]/, "", s); gsub(/,/, " ", s); return s }
    /^[^ #]/ { insec = ($0 ~ /^"?\/(sim_bridge|\*\*)"?:/); inteam = 0; next }
    !insec { next }
    /^[ ]*#/ { next }
    {
      match($0, /^ */); ind = RLENGTH
      if (inteam && ind <= teamind) inteam = 0
      if ($0 ~ /^[ ]*team:[ ]*$/) { inteam = 1; teamind = ind; next }
      if ($0 ~ ("^[ ]*team\\." key ":")) { print flow($0); exit }
      if (inteam && $0 ~ ("^[ ]*" key ":")) { print flow($0); exit }
    }' "$1"
}
# The `platform:` scalar of a node section (`/arm1/arm:`), or nothing.
section_platform() { # $1 file, $2 section (e.g. /arm1/arm)
  awk -v sec="$2" '
    /^[^ #]/ { s = $0; sub(/:.*$/, "", s); gsub(/"/, "", s); insec = (s == sec); next }
    insec && $0 ~ /^[ ]+platform:[ ]*[^ ]/ { v = $0; sub(/^[ ]*platform:[ ]*/, "", v); sub(/[ ]*#.*$/, "", v); gsub(/["\x27]/, "", v); print v; exit }
  ' "$1"
}
arms=$(team_list "$params" arms)
platforms=$(team_list "$params" platforms)
[ -n "$arms" ] || arms=$(team_list params/sim_bridge.yaml arms)
[ -n "$platforms" ] || platforms=$(team_list params/sim_bridge.yaml platforms)
[ -n "$arms" ] || { echo "shape_team.sh: no team.arms in the /sim_bridge section of $params" >&2; exit 2; }
arms_list=$(echo $arms | sed 's/ /, /g')

# --- binaries
bindir=${COOP_BIN_DIR:-${CARGO_TARGET_DIR:-$root/target}/release}
bins="sim_bridge_node arm_node base_coordinator_node object_trajectory_node internal_wrench_node coop_container"
missing=0
for b in $bins; do [ -x "$bindir/$b" ] || missing=1; done
if [ $missing = 1 ]; then
  echo "shape_team.sh: building the node binaries (cargo build --release --bins)" >&2
  (cd "$root" && CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target} cargo build --release --bins) || exit 1
  bindir=${CARGO_TARGET_DIR:-$root/target}/release
fi

role() { [ -f "params/$1.yaml" ] && printf -- '--params-file\nparams/%s.yaml\n' "$1"; }

# --- processes
pids=()
names=()
stopping=0
start() { # name, command...
  local name=$1; shift
  "$@" >"$logdir/$name.log" 2>&1 &
  pids+=($!)
  names+=("$name")
}
stop_all() {
  stopping=1
  local p
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null; done
  for _ in $(seq 1 50); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && return
    sleep 0.1
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
}
on_signal() { echo "shape_team.sh: interrupted, stopping the team" >&2; stop_all; exit 130; }
trap on_signal INT TERM
trap 'if [ $stopping = 0 ]; then stop_all; fi' EXIT

# --- nodes -> processes. node GROUP NAME KIND ROS_ARGS... : in the process shape it starts KIND's binary,
# otherwise it appends `--node KIND --ros-args ROS_ARGS --` to the container of GROUP (started by launch_groups).
groups=()
node() {
  local group=$1 name=$2 kind=$3; shift 3
  if [ "$shape" = process ]; then
    start "$name" "$bindir/${kind}_node" --ros-args "$@"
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

common=(-p "mode:=$mode")
simargs=($(role sim_bridge) --params-file "$params" "${common[@]}"
         -p "summary_file:=$logdir/sim_summary.json" -p "trace_file:=$logdir/object_trace.csv")
if [ -n "$duration" ]; then
  case "$duration" in *.*|*e*) ;; *) duration="$duration.0" ;; esac   # a ROS double parameter
  simargs+=(-p "duration:=$duration")
fi
simargs+=("${extra[@]}")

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

# --- run: until the sim bridge ends (duration, Ctrl-C), a process fails, or the timeout
t_end=""
[ -n "$timeout" ] && t_end=$(( $(date +%s) + ${timeout%.*} ))
failed=""
while :; do
  if ! kill -0 "$sim_pid" 2>/dev/null; then break; fi
  for i in "${!pids[@]}"; do
    if ! kill -0 "${pids[$i]}" 2>/dev/null; then failed="${names[$i]}"; break 2; fi
  done
  if [ -n "$t_end" ] && [ "$(date +%s)" -ge "$t_end" ]; then failed="timeout (${timeout} s)"; break; fi
  sleep 0.1
done
[ -n "$failed" ] && echo "shape_team.sh: $failed ended early, stopping the team" >&2
stop_all
rc=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}"; c=$?
  if [ $c != 0 ]; then
    echo "shape_team.sh: ${names[$i]} exited with $c (log: $logdir/${names[$i]}.log)" >&2
    tail -n 5 "$logdir/${names[$i]}.log" | sed 's/^/    /' >&2
    rc=1
  fi
done
[ -n "$failed" ] && rc=1
[ $rc = 0 ] && echo "shape_team.sh: every process exited cleanly; summaries in $logdir" >&2
exit $rc
