# Shared parts of launch_scripts/team.sh and launch_scripts/shape_team.sh (sourced, not a command): the
# options both take, the team layout from the parameter file, the node binaries, the processes (started with
# their logs, stopped on exit, Ctrl-C or failure), the run until the sim bridge ends, and the exit code.
#
# The sourcing script sets `me` (its name, for messages) and `root` (the workspace root), and defines
# `usage`; it then calls, in this order: team_defaults, team_option for each option it does not take
# itself, team_check_mode, team_prepare, team_layout, team_binaries, team_traps, team_node_args, start
# (per process), and last team_run with `sim_pid` set.

# Defaults of the options both scripts take.
team_defaults() {
  params=params/paper_unbiased.yaml
  mode=lockstep
  duration=""
  logdir=""
  timeout=""
  internal=1
  markers=0
  record=""
  record_topics=""
  extra=()
  supextra=()
  keep_going=0
}

# One of the common options at "$@": sets `shifted` (how many words it took; `--` takes the rest as the
# sim bridge's extra ROS arguments). Returns 1 for an option it does not know.
team_option() {
  case "$1" in
    --params) params=${2:?--params needs a file}; shifted=2 ;;
    --mode) mode=${2:?--mode needs lockstep or realtime}; shifted=2 ;;
    --duration) duration=${2:?--duration needs seconds}; shifted=2 ;;
    --log-dir) logdir=${2:?--log-dir needs a directory}; shifted=2 ;;
    --timeout) timeout=${2:?--timeout needs seconds}; shifted=2 ;;
    --no-internal-wrench) internal=0; shifted=1 ;;
    --markers) markers=1; shifted=1 ;;
    --record) record=${2:?--record needs a bag folder}; shifted=2 ;;
    --record-topics) record_topics=${2:?--record-topics needs a regex}; shifted=2 ;;
    --supervisor-param) supextra+=(-p "${2:?--supervisor-param needs NAME:=VALUE}"); shifted=2 ;;
    --keep-going) keep_going=1; shifted=1 ;;
    --) extra=("${@:2}"); shifted=$# ;;
    -h|--help) usage; exit 0 ;;
    *) return 1 ;;
  esac
}

team_check_mode() {
  case "$mode" in lockstep|realtime) ;; *) echo "$me: --mode must be lockstep or realtime, got '$mode'" >&2; exit 2 ;; esac
}

# Goes to the workspace root, checks the parameter file; loopback discovery unless the environment chose;
# makes the log directory (a new one under /tmp without --log-dir), absolute.
team_prepare() {
  cd "$root" || exit 2
  [ -f "$params" ] || { echo "$me: parameter file '$params' not found" >&2; exit 2; }
  export ROS_AUTOMATIC_DISCOVERY_RANGE=${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}
  if [ -z "$logdir" ]; then logdir=$(mktemp -d /tmp/coop_team.XXXXXX); fi
  mkdir -p "$logdir" || exit 2
  logdir=$(cd "$logdir" && pwd)
}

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

# A scalar of the /sim_bridge section (e.g. duration), or nothing.
team_scalar() { # $1 file, $2 key
  awk -v key="$2" '
    /^[^ #]/ { insec = ($0 ~ /^"?\/sim_bridge"?:/); next }
    insec && $0 ~ ("^[ ]+" key ":[ ]*[^ ]") { v = $0; sub("^[ ]*" key ":[ ]*", "", v); sub(/[ ]*#.*$/, "", v); print v; exit }
  ' "$1"
}

# Sets `arms`, `platforms` (space separated) and `arms_list` (comma separated) from $params, falling back to
# params/sim_bridge.yaml.
team_layout() {
  arms=$(team_list "$params" arms)
  platforms=$(team_list "$params" platforms)
  [ -n "$arms" ] || arms=$(team_list params/sim_bridge.yaml arms)
  [ -n "$platforms" ] || platforms=$(team_list params/sim_bridge.yaml platforms)
  [ -n "$arms" ] || { echo "$me: no team.arms in the /sim_bridge section of $params" >&2; exit 2; }
  arms_list=$(echo $arms | sed 's/ /, /g')
  platforms_list=$(echo $platforms | sed 's/ /, /g')
}

# Sets `bindir`: $COOP_BIN_DIR, else ${CARGO_TARGET_DIR:-<root>/target}/release; builds every binary
# (`cargo build --release --bins`) only when one of "$@" is missing there.
team_binaries() {
  bindir=${COOP_BIN_DIR:-${CARGO_TARGET_DIR:-$root/target}/release}
  local b missing=0
  for b in "$@"; do [ -x "$bindir/$b" ] || missing=1; done
  if [ $missing = 1 ]; then
    echo "$me: building the node binaries (cargo build --release --bins)" >&2
    (cd "$root" && CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-$root/target} cargo build --release --bins) || exit 1
    bindir=${CARGO_TARGET_DIR:-$root/target}/release
  fi
}

# The role defaults params/<role>.yaml as ROS arguments, when the file exists.
role() { [ -f "params/$1.yaml" ] && printf -- '--params-file\nparams/%s.yaml\n' "$1"; }

# The binaries --markers needs besides the others' (markers_node), or nothing without it.
markers_binaries() { if [ "$markers" = 1 ]; then echo markers_node; fi; }

# Sets `markargs`: the markers node's ROS arguments for --markers (its role defaults params/markers.yaml,
# then the team's parameter file: use_sim_time, a /markers section if it has one). Call after team_prepare.
team_markers_args() {
  markargs=($(role markers) --params-file "$params")
}

# --- processes
pids=()
names=()
stopping=0
start() { # name, command...
  local name=$1; shift
  "$@" >"$logdir/$name.log" 2>&1 &
  pids+=($!)
  echo $! >"$logdir/$name.pid"
  names+=("$name")
}
# SIGINT to the processes given, SIGKILL to those still running 5 s later.
stop_pids() {
  [ $# = 0 ] && return
  local p
  for p in "$@"; do kill -INT "$p" 2>/dev/null; done
  for _ in $(seq 1 50); do
    local alive=0
    for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && return
    sleep 0.1
  done
  for p in "$@"; do kill -KILL "$p" 2>/dev/null; done
}
# Every process, a recorder process last: it takes the samples the others deliver as they close (and
# reads the publish counts they write then, team_record_args).
stop_all() {
  stopping=1
  local i team=() last=()
  for i in "${!pids[@]}"; do
    if [ "${names[$i]}" = recorder ]; then last+=("${pids[$i]}"); else team+=("${pids[$i]}"); fi
  done
  stop_pids "${team[@]}"
  stop_pids "${last[@]}"
}
on_signal() { echo "$me: interrupted, stopping the team" >&2; stop_all; exit 130; }
# Every process started is stopped on Ctrl-C, TERM and exit.
team_traps() {
  trap on_signal INT TERM
  trap 'if [ $stopping = 0 ]; then stop_all; fi' EXIT
}

# Sets `common` (every node's ROS arguments after its parameter files), `simargs` (the sim bridge's ROS
# arguments: its parameters, the summary and trace files in the log directory, --duration, the extra ones
# after `--`) and `supargs` (the supervisor's: the team's arms and platforms, the task's duration (--duration,
# else the /sim_bridge section's), its summary, the --supervisor-param ones).
team_node_args() {
  common=(-p "mode:=$mode")
  simargs=($(role sim_bridge) --params-file "$params" "${common[@]}"
           -p "summary_file:=$logdir/sim_summary.json" -p "trace_file:=$logdir/object_trace.csv")
  supargs=($(role supervisor) --params-file "$params" "${common[@]}"
           -p "team.arms:=[$arms_list]" -p "team.platforms:=[$platforms_list]"
           -p "summary_file:=$logdir/supervisor_summary.json")
  local d=$duration
  [ -n "$d" ] || d=$(team_scalar "$params" duration)
  if [ -n "$d" ]; then
    case "$d" in *.*|*e*) ;; *) d="$d.0" ;; esac   # a ROS double parameter
    [ -n "$duration" ] && simargs+=(-p "duration:=$d")
    supargs+=(-p "duration:=$d")
  fi
  simargs+=("${extra[@]}")
  supargs+=("${supextra[@]}")
}

# Sets `recargs`: the recorder's ROS arguments for `--record DIR` (every topic, or those --record-topics REGEX
# matches, into the bag folder DIR; its per-topic counts into $logdir/record_summary.json; lockstep: a full
# queue waits, realtime: it drops and counts). Nothing without --record. Outside the team shape the recorder
# is a process over DDS, a late joiner: when it records every topic the supervisor waits for it (recorder.node;
# lockstep: the hardware holds step 0 until the recorder holds every step topic from its first message; with
# --record-topics it does not wait, and what a topic's writer wrote before the recorder joined is counted
# missing). Call after team_node_args.
team_record_args() {
  recargs=()
  [ -n "$record" ] || return 0
  mkdir -p "$(dirname "$record")" || exit 2
  record=$(cd "$(dirname "$record")" && pwd)/$(basename "$record")
  local full=wait; [ "$mode" = realtime ] && full=drop
  local which=(-p all:=true); [ -n "$record_topics" ] && which=(-p "regex:=$record_topics")
  recargs=(-p "output:=$record" "${which[@]}" -p "summary_file:=$logdir/record_summary.json" -p "queue_full:=$full")
  [ "${shape:-process}" = team ] && return 0
  # a recorder process over DDS: (every topic only: with --record-topics the step topics the supervisor
  # waits for may not be selected) the supervisor holds step 0 for it; every process counts what it
  # publishes (COOP_PUBLISHED_REPORT, written as it closes; stop_all stops the recorder last), so the
  # recorder counts what its bag lacks exactly, not from sequence numbers
  [ -n "$record_topics" ] || supargs+=(-p "recorder.node:=/recorder")
  rm -rf "$logdir/published"
  export COOP_PUBLISHED_REPORT="$logdir/published"
  recargs+=(-p "publisher_counts:=$logdir/published")
}

# On a timeout: what every thread of every process is waiting in (a stuck start leaves evidence): per
# process $logdir/NAME.threads with each thread's name, state, kernel wait channel and syscall, and the
# user-space backtraces when gdb is installed.
dump_threads() {
  local i p t f
  for i in "${!pids[@]}"; do
    p=${pids[$i]}; f="$logdir/${names[$i]}.threads"
    kill -0 "$p" 2>/dev/null || continue
    { for t in /proc/"$p"/task/*; do
        echo "$(cat "$t/comm" 2>/dev/null) [$(basename "$t")]: state $(sed 's/.*) //' "$t/stat" 2>/dev/null | cut -d' ' -f1)," \
             "wchan $(cat "$t/wchan" 2>/dev/null), syscall $(cut -d' ' -f1 "$t/syscall" 2>/dev/null)"
      done
      if command -v gdb >/dev/null; then timeout 30 gdb -p "$p" -batch -ex "thread apply all bt" 2>&1 | grep -v "^\[New LWP"; fi
    } > "$f" 2>&1
  done
  echo "$me: every process's threads at the timeout: $logdir/*.threads" >&2
}

# --- run: until the sim bridge ($sim_pid) ends (duration, Ctrl-C), a process fails, or the timeout; then
# every process is stopped and the script exits 0 if every one exited 0, else 1. $1: what a process is
# called in the last message (node, process).
team_run() {
  local what=$1 t_end="" failed="" ended=" " i c rc=0
  [ -n "$timeout" ] && t_end=$(( $(date +%s) + ${timeout%.*} ))
  while :; do
    if ! kill -0 "$sim_pid" 2>/dev/null; then break; fi
    for i in "${!pids[@]}"; do
      # (the sim bridge may end between the check above and this one: that is its normal end, no failure)
      [ "${pids[$i]}" = "$sim_pid" ] && continue
      [[ "$ended" == *" $i "* ]] && continue
      if ! kill -0 "${pids[$i]}" 2>/dev/null; then
        [ "$keep_going" = 1 ] || { failed="${names[$i]}"; break 2; }
        echo "$me: ${names[$i]} ended early; --keep-going: the team goes on (its supervisor stops it safely)" >&2
        ended+="$i "
      fi
    done
    if [ -n "$t_end" ] && [ "$(date +%s)" -ge "$t_end" ]; then failed="timeout (${timeout} s)"; dump_threads; break; fi
    sleep 0.1
  done
  [ -n "$failed" ] && echo "$me: $failed ended early, stopping the team" >&2
  stop_all
  for i in "${!pids[@]}"; do
    wait "${pids[$i]}"; c=$?
    if [ $c != 0 ]; then
      echo "$me: ${names[$i]} exited with $c (log: $logdir/${names[$i]}.log)" >&2
      tail -n 5 "$logdir/${names[$i]}.log" | sed 's/^/    /' >&2
      rc=1
    fi
  done
  [ -n "$failed" ] && rc=1
  [ "$ended" = " " ] || rc=1
  [ $rc = 0 ] && echo "$me: every $what exited cleanly; summaries in $logdir" >&2
  exit $rc
}
