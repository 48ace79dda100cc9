#!/usr/bin/env bash
# Runs an outside subscriber against a live omni graph and reaps both.
#
#   run_with_graph.sh OMNI_BIN LAUNCH_FILE CLOCK_READERS WORK_DIR -- SUBSCRIBER ARGS...
#
# In SUBSCRIBER ARGS, @LOG@ is replaced by the controller log path and
# @READY@ by a file the subscriber creates once it is ready for the run.
# Order: subscriber first (it waits for the graph's writers), then the graph
# (its plant waits for CLOCK_READERS /clock readers before step 0). Exit code
# is the subscriber's; the graph must also exit 0.
set -uo pipefail
omni=$1 launch=$2 clock_readers=$3 work=$4
shift 4
[ "${1:-}" = "--" ] && shift
rm -rf "$work" && mkdir -p "$work"
log="$work/omni.log" ready="$work/ready"
args=()
for a in "$@"; do a=${a//@LOG@/$log}; a=${a//@READY@/$ready}; args+=("$a"); done

sub_pid="" graph_pid=""
cleanup() {
  for p in $graph_pid $sub_pid; do kill -TERM "$p" 2>/dev/null; done
  for p in $graph_pid $sub_pid; do wait "$p" 2>/dev/null; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

"${args[@]}" &
sub_pid=$!
"$omni" launch "$launch" --arg clock_readers="$clock_readers" --log-dir "$work" >"$work/graph.out" 2>&1 &
graph_pid=$!

wait "$sub_pid"; sub_rc=$?; sub_pid=""
# The graph ends by itself after the scenario; give it 30 s.
for _ in $(seq 300); do kill -0 "$graph_pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$graph_pid" 2>/dev/null; then
  echo "ERROR: graph still running 30 s after the subscriber finished"; cat "$work/graph.out"; exit 1
fi
wait "$graph_pid"; graph_rc=$?; graph_pid=""
if [ "$graph_rc" -ne 0 ]; then echo "ERROR: graph exited with $graph_rc"; cat "$work/graph.out"; exit 1; fi
exit "$sub_rc"
