#!/usr/bin/env bash
# Builds the project (installing what is missing) and runs every test with ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OMNI_BUILD_DIR:-$root/build}"
"$root/bringup/setup.sh"
export OMNI_FASTDDS_PROFILE="${OMNI_FASTDDS_PROFILE:-$root/config/fastdds_loopback.xml}"
cd "$build"
ctest -j "$(nproc)" --output-on-failure --timeout 600 "$@"
