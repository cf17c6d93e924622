#!/usr/bin/env bash
# Starts the whole node suite for the team a parameter file describes, runs it, and stops every process it
# started on exit, Ctrl-C or failure.
#
#   launch_scripts/team.sh [--params FILE] [--mode lockstep|realtime] [--duration S] [--log-dir DIR]
#                          [--timeout S] [--no-internal-wrench] [--shape process|robot|team] [--rt auto|off|always|batch]
#                          [--executor single|threads]
#                          [-- EXTRA_SIM_BRIDGE_ROS_ARGS...]
#
# --shape: process (default) = one process per node; robot = one coop_container per robot, team = the whole
# team and the sim in one coop_container (launch_scripts/shape_team.sh, which runs those two; --rt goes there).
# --rt (default auto): real-time policy; auto = SCHED_FIFO for the sim/arm/coordinator loops (and the DDS threads
# of their processes) in realtime mode; in the process shape the node binaries take it as COOP_RT.
# --executor (robot/team shapes; default single): single = one thread per container steps its nodes, threads = a
# thread per node (shape_team.sh).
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
params=params/paper_unbiased.yaml
mode=lockstep
duration=""
logdir=""
timeout=""
internal=1
extra=()
usage() { sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; }
all_args=("$@")
shape=process
while [ $# -gt 0 ]; do
  case "$1" in
    --params) params=${2:?--params needs a file}; shift 2 ;;
    --mode) mode=${2:?--mode needs lockstep or realtime}; shift 2 ;;
    --duration) duration=${2:?--duration needs seconds}; shift 2 ;;
    --log-dir) logdir=${2:?--log-dir needs a directory}; shift 2 ;;
    --timeout) timeout=${2:?--timeout needs seconds}; shift 2 ;;
    --no-internal-wrench) internal=0; shift ;;
    --shape) shape=${2:?--shape needs process, robot or team}; shift 2 ;;
    --rt) export COOP_RT=${2:?--rt needs auto, off or always}; shift 2 ;; # containers: shape_team.sh; nodes: COOP_RT
    --executor) case "${2:-}" in single|threads) ;; *) echo "team.sh: --executor must be single or threads" >&2; exit 2 ;; esac; shift 2 ;; # containers only
    --) shift; extra=("$@"); break ;;
    -h|--help) usage; exit 0 ;;
    *) echo "team.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$mode" in lockstep|realtime) ;; *) echo "team.sh: --mode must be lockstep or realtime, got '$mode'" >&2; exit 2 ;; esac
case "$shape" in
  process) ;;
  robot|team) exec bash "$root/launch_scripts/shape_team.sh" "${all_args[@]}" ;;
  *) echo "team.sh: --shape must be process, robot or team, got '$shape'" >&2; exit 2 ;;
esac
cd "$root"
[ -f "$params" ] || { echo "team.sh: parameter file '$params' not found" >&2; exit 2; }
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
arms=$(team_list "$params" arms)
platforms=$(team_list "$params" platforms)
[ -n "$arms" ] || arms=$(team_list params/sim_bridge.yaml arms)
[ -n "$platforms" ] || platforms=$(team_list params/sim_bridge.yaml platforms)
[ -n "$arms" ] || { echo "team.sh: no team.arms in the /sim_bridge section of $params" >&2; exit 2; }
arms_list=$(echo $arms | sed 's/ /, /g')

# --- binaries
bindir=${COOP_BIN_DIR:-${CARGO_TARGET_DIR:-$root/target}/release}
bins="sim_bridge_node arm_node base_coordinator_node object_trajectory_node internal_wrench_node"
missing=0
for b in $bins; do [ -x "$bindir/$b" ] || missing=1; done
if [ $missing = 1 ]; then
  echo "team.sh: building the node binaries (cargo build --release --bins)" >&2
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
on_signal() { echo "team.sh: interrupted, stopping the team" >&2; stop_all; exit 130; }
trap on_signal INT TERM
trap 'if [ $stopping = 0 ]; then stop_all; fi' EXIT

common=(-p "mode:=$mode")
simargs=(--ros-args $(role sim_bridge) --params-file "$params" "${common[@]}"
         -p "summary_file:=$logdir/sim_summary.json" -p "trace_file:=$logdir/object_trace.csv")
if [ -n "$duration" ]; then
  case "$duration" in *.*|*e*) ;; *) duration="$duration.0" ;; esac   # a ROS double parameter
  simargs+=(-p "duration:=$duration")
fi
simargs+=("${extra[@]}")

for a in $arms; do
  start "$a" "$bindir/arm_node" --ros-args -r "__ns:=/$a" $(role arm) --params-file "$params" "${common[@]}"
done
for p in $platforms; do
  start "$p" "$bindir/base_coordinator_node" --ros-args -r "__ns:=/$p" $(role base_coordinator) --params-file "$params" "${common[@]}"
done
start object_trajectory "$bindir/object_trajectory_node" --ros-args $(role object_trajectory) --params-file "$params" "${common[@]}"
if [ $internal = 1 ]; then
  start internal_wrench "$bindir/internal_wrench_node" --ros-args $(role internal_wrench) --params-file "$params" "${common[@]}" \
    -p "summary_file:=$logdir/internal_wrench_summary.json"
fi
# The sim bridge last, after the others had a moment to discover each other: lockstep recovers lost
# samples by resending, but every pair of nodes that has matched before step 0 is one less to wait for.
sleep 1
start sim_bridge "$bindir/sim_bridge_node" "${simargs[@]}"
sim_pid=${pids[-1]}
echo "team.sh: ${#pids[@]} nodes (arms: $arms_list; platforms: $platforms) on ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}, mode $mode, logs in $logdir" >&2

# --- run: until the sim bridge ends (duration, Ctrl-C), a node fails, or the timeout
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
[ -n "$failed" ] && echo "team.sh: $failed ended early, stopping the team" >&2
stop_all
rc=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}"; c=$?
  if [ $c != 0 ]; then
    echo "team.sh: ${names[$i]} exited with $c (log: $logdir/${names[$i]}.log)" >&2
    tail -n 5 "$logdir/${names[$i]}.log" | sed 's/^/    /' >&2
    rc=1
  fi
done
[ -n "$failed" ] && rc=1
[ $rc = 0 ] && echo "team.sh: every node exited cleanly; summaries in $logdir" >&2
exit $rc
