#!/usr/bin/env bash
# omni-param and omni-lifecycle (tools/omni_tools/params.py, native backend) against a running
# controller, as a user runs them from the source tree: list, get, describe, set (valid, out of
# range, read-only), dump (a file --params takes again: `omni container --params` with it
# reads the same values back), and the lifecycle get/list/set.
#
#   param_tools_test.sh OMNI_BIN SOURCE_DIR WORK_DIR PYTHON
set -uo pipefail
omni=$1 src=$2 work=$3 py=$4
bin="$src/tools/omni_tools/bin"
rm -rf "$work" && mkdir -p "$work"
fail=0
check() {  # what, expected text, output
  if grep -qF -- "$2" <<<"$3"; then echo "ok   $1"; else echo "FAIL $1: expected '$2' in:"; echo "$3"; fail=1; fi
}
pids=()
cleanup() { for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; }
trap cleanup EXIT
"$omni" container --params "$src/config/paper_scenario.yaml" --component controller >"$work/container.out" 2>&1 &
pids+=($!)
n=/omni/controller
out=$("$py" "$bin/omni-param" list $n 2>&1); check list "rbf.eta" "$out"
out=$("$py" "$bin/omni-param" get $n rbf.eta lambda 2>&1); check get "rbf.eta: [30.0, 30.0, 35.0]" "$out"
out=$("$py" "$bin/omni-param" describe $n rbf.eta inertia_scale 2>&1)
check describe "changeable at run time" "$out"; check describe-ro "inertia_scale: double (read-only)" "$out"
out=$("$py" "$bin/omni-param" set $n rbf.eta "[40, 40, 45]" 2>&1); rc=$?
check set "$n rbf.eta: set" "$out"; [ $rc -eq 0 ] || { echo "FAIL set: exit $rc"; fail=1; }
out=$("$py" "$bin/omni-param" get $n rbf.eta 2>&1); check get-after-set "rbf.eta: [40.0, 40.0, 45.0]" "$out"
out=$("$py" "$bin/omni-param" set $n torque_limit -1 2>&1); rc=$?
check set-invalid "key 'controller.torque_limit': value -1 is outside the allowed range (0, 1000000]" "$out"
[ $rc -eq 1 ] || { echo "FAIL set-invalid: exit $rc"; fail=1; }
out=$("$py" "$bin/omni-param" set $n inertia_scale 1.2 2>&1); check set-read-only "read-only" "$out"
"$py" "$bin/omni-param" dump $n -o "$work/dump.yaml" || fail=1
check dump "/omni/controller:" "$(cat "$work/dump.yaml")"
out=$("$py" "$bin/omni-lifecycle" get $n 2>&1); check lifecycle-get "active [3]" "$out"
out=$("$py" "$bin/omni-lifecycle" list $n 2>&1); check lifecycle-list "- deactivate [4]" "$out"
out=$("$py" "$bin/omni-lifecycle" set $n deactivate 2>&1); check lifecycle-set "Transitioning successful" "$out"
out=$("$py" "$bin/omni-lifecycle" get $n 2>&1); check lifecycle-after "inactive [2]" "$out"
out=$("$py" "$bin/omni-lifecycle" set $n deactivate 2>&1); check lifecycle-refused "refused" "$out"
cleanup; pids=()
# The dump is a parameter file: a controller started on it alone serves the dumped values.
"$omni" container --params "$work/dump.yaml" --component controller >"$work/container2.out" 2>&1 &
pids+=($!)
out=$("$py" "$bin/omni-param" get $n rbf.eta torque_limit 2>&1)
check dump-reloaded "rbf.eta: [40.0, 40.0, 45.0]" "$out"
[ $fail -eq 0 ] && echo "PARAM TOOLS OK"
exit $fail
