#!/usr/bin/env bash
# The suite benchmark (issue 7): builds the release binaries, runs `coop-bench run` (lockstep throughput of
# the paper's team in each deployment shape, realtime 1 kHz timing and sensor-to-reference latency per arm,
# CPU and peak RSS per process, scaling to 2/4/8/16 arms), writes DIR/bench/results.json and
# DIR/bench/table.md, and prints the table.
#
#   launch_scripts/bench_suite.sh [--quick] [--out DIR] [--no-build] [--bin-dir DIR] [--domain-base N]
#                                 [--only NAME_PART]... [--repeat N]
#
# --quick     short runs (CI): lockstep 2 s, realtime 1 s, scaling 2 s of trajectory time per case;
#             default (full): lockstep and scaling 10 s, realtime 20 s.
# --out       results directory (default /tmp/coop_bench): DIR/bench/results.json, table.md, logs/<case>/
#             (logs/<case>/runK/ for run K with --repeat; results.json names the median run's).
# --no-build  do not run `cargo build --release --bins` (binaries from --bin-dir or the target directory).
# --domain-base  first ROS_DOMAIN_ID (default 60; case i uses base + i mod 17).
# --only      run only the cases whose name contains the text (repeatable; no schema check then).
# --repeat    run every case N times (rounds over all cases; this 2-core VM's figures vary by 10-30 % run to
#             run): each case's median run, with the min-max range in the table.
# Binaries: ${CARGO_TARGET_DIR:-<root>/target}/release unless --bin-dir. Exit code: 0 if every run
# succeeded and results.json passed its check, 1 otherwise, 2 for bad usage.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
build=1
bindir=""
args=()
usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) args+=(--quick); shift ;;
    --out) args+=(--out "${2:?--out needs a directory}"); shift 2 ;;
    --no-build) build=0; shift ;;
    --bin-dir) bindir=${2:?--bin-dir needs a directory}; shift 2 ;;
    --domain-base) args+=(--domain-base "${2:?--domain-base needs a number}"); shift 2 ;;
    --only) args+=(--only "${2:?--only needs a name part}"); shift 2 ;;
    --repeat) args+=(--repeat "${2:?--repeat needs a number}"); shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "bench_suite.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
target=${CARGO_TARGET_DIR:-$root/target}
if [ $build = 1 ]; then
  echo "bench_suite.sh: building the release binaries (cargo build --release --bins)" >&2
  (cd "$root" && CARGO_TARGET_DIR=$target cargo build --release --bins) || exit 1
fi
[ -n "$bindir" ] || bindir=$target/release
[ -x "$bindir/coop-bench" ] || { echo "bench_suite.sh: no $bindir/coop-bench (build it, or pass --bin-dir)" >&2; exit 2; }
echo "bench_suite.sh: $(nproc) cores, load: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
exec "$bindir/coop-bench" run --root "$root" --bin-dir "$bindir" "${args[@]}"
