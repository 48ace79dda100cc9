#!/usr/bin/env bash
# omni-param and omni-lifecycle (tools/omni_tools/params.py, native backend) against a running
# controller, as a user runs them from the source tree: list, get, describe, set (valid, out of
# range, read-only), dump (a file --params takes again: `omni container --params` with it
# reads the same values back), and the lifecycle get/list/set. Then a lockstep run of the paper's
# graph (paced to 5x real time: 12 s) in which omni-param sets the controller's rbf.eta and the
# trajectory's speed: the same two changes scripted with --set-at at the steps the sidecars
# name give the byte-identical log.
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
cleanup; pids=()
lockstep() {  # DIR MAX_SPEED [--set-at ...] (max speed 0: as fast as the graph answers)
  local d=$1 speed=$2; shift 2
  mkdir -p "$d"
  "$omni" container --params "$src/config/paper_scenario.yaml" --set plant.lockstep.max_speed="$speed" \
    --component trajectory --component plant --component observer --component controller --log-dir "$d" "$@" \
    >"$d/container.out" 2>&1
}
lockstep "$work/live" 5 & pids+=($!)
sleep 1
out=$("$py" "$bin/omni-param" set $n rbf.eta "[60, 60, 70]" 2>&1); check live-set "$n rbf.eta: set" "$out"
out=$("$py" "$bin/omni-param" set /omni/trajectory speed 0.5 2>&1); check live-speed "/omni/trajectory speed: set" "$out"
wait "${pids[0]}" || { echo "FAIL the live run: $(cat "$work/live/container.out")"; fail=1; }
pids=()
side=$(cat "$work/live/omni.controller.params.log" 2>/dev/null); tside=$(cat "$work/live/omni.trajectory.params.log" 2>/dev/null)
check live-sidecar "/omni/controller rbf.eta=[60, 60, 70] (parameter service)" "$side"
check live-speed-sidecar "/omni/trajectory speed=0.5 (parameter service)" "$tside"
step=$(sed -n 's/^step=\([0-9]*\) .*/\1/p' <<<"$side" | head -1)
tstep=$(sed -n 's/^step=\([0-9]*\) .*/\1/p' <<<"$tside" | head -1)
if [ -n "$step" ] && [ -n "$tstep" ]; then
  lockstep "$work/scripted" 0 --set-at "$step" 'controller.rbf.eta=[60, 60, 70]' --set-at "$tstep" trajectory.speed=0.5
  if cmp -s "$work/live/omni.log" "$work/scripted/omni.log"; then
    echo "ok   live omni-param sets at steps $step and $tstep give the log of --set-at at those steps"
  else
    echo "FAIL live omni-param sets at steps $step and $tstep and --set-at at those steps gave different logs"; fail=1
  fi
  lockstep "$work/unchanged" 0
  cmp -s "$work/live/omni.log" "$work/unchanged/omni.log" && { echo "FAIL the live changes had no effect"; fail=1; }
fi
[ $fail -eq 0 ] && echo "PARAM TOOLS OK"
exit $fail
