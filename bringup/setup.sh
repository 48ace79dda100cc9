#!/usr/bin/env bash
# Installs the Debian packages of bringup/debian-packages.txt that are missing, then
# configures and builds the project into build/ (override with OMNI_BUILD_DIR). Used by
# run_paper.sh and run_tests.sh. What counts as installed: bringup/missing_packages.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OMNI_BUILD_DIR:-$root/build}"
list="$root/bringup/debian-packages.txt"

mapfile -t missing < <("$root/bringup/missing_packages.sh" "$list")
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# OMNI_CMAKE_ARGS: extra configure arguments (word-split), e.g. -DOMNI_SANITIZE=address (.ci/run).
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 \
  -DOMNI_PACKAGE_LIST="$list" ${OMNI_CMAKE_ARGS:-} >&2
cmake --build "$build" -j "$(nproc)" >&2
