#!/usr/bin/env bash
# Records a team run into a rosbag2 bag folder (MCAP storage) with recorder_node.
#
#   launch_scripts/record.sh run   [--out DIR] [--select SEL] [--] COMMAND [ARGS...]
#       starts the recorder, runs COMMAND (e.g. launch_scripts/team.sh ...), then stops the
#       recorder cleanly (SIGINT: the bag gets its summary and metadata.yaml); exits with
#       COMMAND's status, or 1 if the recorder failed.
#   launch_scripts/record.sh start [--out DIR] [--select SEL] [--state FILE]
#       starts the recorder in the background and returns once it is recording.
#   launch_scripts/record.sh stop  [--state FILE] [--timeout S]
#       stops a recorder started with `start` (SIGINT, then waits; SIGKILL after the timeout).
#
# SEL: team (default: every topic of the team graph: /clock, /tf, /team/status, /object/*,
#      /armN/*, /platformN/*, /*/robot_description), control (the 1 kHz loop only:
#      /armN/{joint_states,wrench,joint_reference}), all (every topic), or a regex of full names.
# DIR defaults to out/bags/team_YYYYmmdd_HHMMSS. The recorder's log is DIR.log.
# Environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE (default LOCALHOST) as for the team;
# RECORDER_BIN (default: $CARGO_TARGET_DIR or target, release build); extra recorder parameters
# in RECORDER_ARGS (e.g. RECORDER_ARGS="-p compression:=none").
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"

usage() { sed -n 2,21p "$0" | sed 's/^# \{0,1\}//'; }
die() { echo "record.sh: $*" >&2; exit 2; }

cmd="${1:-}"
[ -n "$cmd" ] || { usage; exit 2; }
shift
out=""
select="team"
state="${TMPDIR:-/tmp}/coop_record_${ROS_DOMAIN_ID:-0}.state"
timeout=20
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --select) select="$2"; shift 2 ;;
    --state) state="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) usage; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) break ;;
  esac
done

export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
bin="${RECORDER_BIN:-${CARGO_TARGET_DIR:-$root/target}/release/recorder_node}"

selection_args() {
  case "$select" in
    team) echo "-p regex:=/clock|/tf|/team/status|/object/.*|/arm[0-9]+/.*|/platform[0-9]+/.*|/[^/]+/robot_description" ;;
    control) echo "-p regex:=/arm[0-9]+/(joint_states|wrench|joint_reference)" ;;
    all) echo "-p all:=true" ;;
    *) echo "-p regex:=$select" ;;
  esac
}

start() {
  [ -x "$bin" ] || die "no recorder binary at $bin (cargo build --release -p coop_recorder, or set RECORDER_BIN)"
  [ -n "$out" ] || out="$root/out/bags/team_$(date +%Y%m%d_%H%M%S)"
  mkdir -p "$(dirname "$out")"
  local log="$out.log"
  # shellcheck disable=SC2046,SC2086
  "$bin" --ros-args -p output:="$out" $(selection_args) ${RECORDER_ARGS:-} >"$log" 2>&1 &
  local pid=$!
  # recording once the bag exists and the node says so (bounded wait)
  local i=0
  until grep -q "recording into" "$log" 2>/dev/null; do
    if ! kill -0 "$pid" 2>/dev/null; then
      wait "$pid" || true
      cat "$log" >&2
      die "the recorder did not start (log: $log)"
    fi
    i=$((i + 1))
    [ "$i" -lt 200 ] || { kill -KILL "$pid" 2>/dev/null || true; die "the recorder did not start within 20 s (log: $log)"; }
    sleep 0.1
  done
  printf '%s %s %s\n' "$pid" "$out" "$log" >"$state"
  echo "record.sh: recording into $out (pid $pid, log $log)" >&2
}

stop() {
  [ -f "$state" ] || die "no recorder state file $state (was it started with 'record.sh start'?)"
  local pid bag log
  read -r pid bag log <"$state"
  rm -f "$state"
  if kill -0 "$pid" 2>/dev/null; then
    kill -INT "$pid"
    local i=0
    while kill -0 "$pid" 2>/dev/null; do
      # exited but not yet reaped (a child of this shell)
      [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ] || break
      i=$((i + 1))
      if [ "$i" -ge $((timeout * 10)) ]; then
        kill -KILL "$pid" 2>/dev/null || true
        echo "record.sh: the recorder did not stop within ${timeout} s; killed (complete chunks of $bag are readable, no summary)" >&2
        return 1
      fi
      sleep 0.1
    done
  fi
  # a child of this shell (run): its exit status; else judge by the log
  if wait "$pid" 2>/dev/null; then :; else
    local st=$?
    if [ "$st" -ne 127 ]; then
      echo "record.sh: the recorder failed (exit $st), see $log" >&2
      tail -n 5 "$log" >&2
      return 1
    fi
  fi
  if grep -q "recorder_node: error" "$log"; then
    grep "recorder_node: error" "$log" >&2
    return 1
  fi
  [ -f "$bag/metadata.yaml" ] || { echo "record.sh: $bag/metadata.yaml is missing, see $log" >&2; return 1; }
  echo "record.sh: $(grep -o 'recorded [0-9]* messages on [0-9]* topics.*' "$log" | head -n 1)" >&2
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  run)
    [ $# -gt 0 ] || die "run needs a COMMAND"
    start
    trap 'stop || true' INT TERM
    set +e
    "$@"
    st=$?
    set -e
    trap - INT TERM
    if ! stop; then exit 1; fi
    exit "$st"
    ;;
  -h|--help|help) usage ;;
  *) die "unknown command '$cmd' (start, stop, run; see --help)" ;;
esac
