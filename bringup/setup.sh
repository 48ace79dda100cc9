#!/usr/bin/env bash
# Installs the Debian packages of bringup/debian-packages.txt that are missing, then
# configures and builds the project into build/ (override with OMNI_BUILD_DIR). Used by
# run_paper.sh and run_tests.sh.
# What counts as installed: bringup/missing_packages.sh.
#
# OMNI_SETUP_LOG=FILE: apt's and the build's output go to FILE instead of stderr (the
# main job's screen shows only its results); on failure the file is printed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OMNI_BUILD_DIR:-$root/build}"
list="$root/bringup/debian-packages.txt"

log="${OMNI_SETUP_LOG:-}"
if [[ -n "$log" ]]; then
  mkdir -p "$(dirname "$log")"
  : >"$log"
  exec 3>>"$log"
else
  exec 3>&2
fi
fail() {
  echo "setup: $1" >&2
  if [[ -n "$log" ]]; then
    echo "setup: the output follows (also in $log)" >&2
    cat "$log" >&2
  fi
  exit 1
}

mapfile -t missing < <("$root/bringup/missing_packages.sh" "$list")
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq >&3 2>&3 || fail "apt-get update failed"
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&3 2>&3 \
    || fail "apt-get install ${missing[*]} failed"
fi

# OMNI_CMAKE_ARGS: extra configure arguments (word-split), e.g. -DOMNI_SANITIZE=address (.ci/run).
[[ -n "$log" ]] && echo "setup: configuring and building into $build (output in $log)" >&2
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DOMNI_PACKAGE_LIST="$list" ${OMNI_CMAKE_ARGS:-} >&3 2>&3 || fail "configure failed"
cmake --build "$build" -j "$(nproc)" >&3 2>&3 || fail "build failed"
