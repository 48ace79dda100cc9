#!/usr/bin/env bash
# The main job: the paper's numerical study (Sec. 4.1) through the DDS component graph in
# lockstep, both controllers side by side (/conventional and /intelligent, one container
# each), then Table 1 for the run and for the authors' published robot logs.
# Logs go to out/paper/ (override with OMNI_OUT); the Fig. 5 panels and report.md of the
# simulation to out/paper/report/, the experiment's Fig. 7 to out/paper/experiment/.
# Output: setup.sh's progress lines (its apt/cmake/ninja output in build/setup.log), one
# line for the run, then the results.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${OMNI_BUILD_DIR:-$root/build}"
out="${OMNI_OUT:-$root/out/paper}"
"$root/bringup/setup.sh"
omni="$build/bin/omni"
export OMNI_FASTDDS_PROFILE="${OMNI_FASTDDS_PROFILE:-$root/config/fastdds_loopback.xml}"
mkdir -p "$out"
rm -f "$out"/conventional.log "$out"/intelligent.log
printf 'run_paper: the paper'"'"'s scenario through the DDS graph, both controllers (bringup/paper_both.yaml) ... ' >&2
start=${EPOCHREALTIME/./}   # microseconds
if ! "$omni" launch "$root/bringup/paper_both.yaml" --log-dir "$out" --quiet; then
  echo "failed" >&2
  exit 1
fi
tenths=$(((${EPOCHREALTIME/./} - start) / 100000))
echo "done ($((tenths / 10)).$((tenths % 10)) s)" >&2
echo
echo "== Simulation (paper Sec. 4.1) through the DDS graph: $out/conventional.log vs $out/intelligent.log"
"$omni" report "$out/conventional.log" "$out/intelligent.log" --from 30 --to 60 --out "$out/report"
ref="$root/../shared/reference-data"
if [[ -f "$ref/robotino_conventional.txt" ]]; then
  echo
  echo "== The authors' robot experiment (reference-data): the paper's Table 1"
  "$omni" report "$ref/robotino_conventional.txt" "$ref/robotino_intelligent.txt" --from 30 --to 60 --out "$out/experiment" --figure 7
fi
