#!/usr/bin/env bash
# Installs the Debian packages of bringup/debian-packages.txt that are missing, then
# configures and builds the project into build/ (override with OMNI_BUILD_DIR). Used by
# run_paper.sh and run_tests.sh. What counts as installed: bringup/missing_packages.sh.
#
# Output contract: one progress line per step on stderr ("setup: installing ...",
# "setup: configuring ...", "setup: building ..."), each ending with its time. The output of
# apt-get, cmake and ninja goes to the log file named on the first line
# (<build>/setup.log); when a step fails, that step's output is printed in full and the
# script exits with the step's status.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OMNI_BUILD_DIR:-$root/build}"
list="$root/bringup/debian-packages.txt"
mkdir -p "$build"
log="$build/setup.log"
: >"$log"
echo "setup: output of apt-get, cmake and ninja goes to $log" >&2

# step TITLE COMMAND...: runs COMMAND with its output appended to the log, prints one line.
step() {
  local title="$1" start=$SECONDS mark rc=0
  shift
  mark=$(wc -l <"$log")
  printf 'setup: %s ... ' "$title" >&2
  echo "== $title: $*" >>"$log"
  "$@" >>"$log" 2>&1 || rc=$?
  if ((rc)); then
    echo "failed (exit $rc) after $((SECONDS - start)) s; its output ($log):" >&2
    tail -n +"$((mark + 1))" "$log" >&2
    exit "$rc"
  fi
  echo "done ($((SECONDS - start)) s)" >&2
}

mapfile -t missing < <("$root/bringup/missing_packages.sh" "$list")
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  step "updating the apt package lists" "${sudo_cmd[@]}" apt-get update
  step "installing ${#missing[@]} Debian packages (${missing[*]})" \
    "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

# OMNI_CMAKE_ARGS: extra configure arguments (word-split), e.g. -DOMNI_SANITIZE=address (.ci/run).
# shellcheck disable=SC2086
step "configuring $build" cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DOMNI_PACKAGE_LIST="$list" ${OMNI_CMAKE_ARGS:-}
step "building (ninja, $(nproc) jobs; minutes the first time, seconds when up to date)" \
  cmake --build "$build" -j "$(nproc)"
