#!/usr/bin/env bash
# Starts a controller alone in a container (it serves its services while it waits for its
# inputs), runs the Cyclone DDS checker against it, and stops the container.
#
#   run_services.sh OMNI_BIN PARAMS WORK_DIR -- CHECKER ARGS...
set -uo pipefail
omni=$1 params=$2 work=$3
shift 3
[ "${1:-}" = "--" ] && shift
rm -rf "$work" && mkdir -p "$work"
"$omni" container --params "$params" --component controller >"$work/container.out" 2>&1 &
pid=$!
trap 'kill -TERM $pid 2>/dev/null; wait $pid 2>/dev/null' EXIT
"$@"
rc=$?
[ $rc -ne 0 ] && cat "$work/container.out"
exit $rc
