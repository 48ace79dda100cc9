#!/usr/bin/env bash
# The Python tools (tools/omni_tools) against running graphs, through the
# native backend (rclpy is not installed here; the tools must say so).
#
#   python_tools_test.sh OMNI_BIN SOURCE_DIR WORK_DIR PYTHON
set -uo pipefail
omni=$1 src=$2 work=$3 py=$4
here=$(cd "$(dirname "$0")" && pwd)
interop="$src/test/interop"
launch="$interop/interop_graph.yaml"
bin="$src/tools/omni_tools/bin"
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# 1. omni-echo prints samples (--json: one JSON object per line), and names its backend.
bash "$interop/run_with_graph.sh" "$omni" "$launch" 2 "$work/echo" -- \
  sh -c "'$py' '$bin/omni-echo' /omni/controller_status --count 5 --json --lockstep >'$work/echo.out' 2>'$work/echo.err'" ||
  { cat "$work/echo.err"; fail "omni-echo run"; }
cat "$work/echo.err"
grep -q "using the bundled native module" "$work/echo.err" || fail "omni-echo did not name the native backend"
if ! "$py" -c "import rclpy" 2>/dev/null; then
  grep -q "rclpy is not importable" "$work/echo.err" || fail "omni-echo did not say that rclpy is missing"
fi
n=$(grep -c '"q_err"' "$work/echo.out")
[ "$n" -eq 5 ] || fail "omni-echo printed $n controller_status samples, expected 5"
head -2 "$work/echo.out"

# 2. omni-log writes the 34-column log; it equals the controller's own log
#    byte for byte and `omni report` reads it.
bash "$interop/run_with_graph.sh" "$omni" "$launch" 2 "$work/log" -- \
  sh -c "'$py' '$bin/omni-log' '$work/omni-log.log' 2>'$work/log.err'" || { cat "$work/log.err"; fail "omni-log run"; }
cat "$work/log.err"
[ -f "$work/log/omni.log" ] || fail "the graph wrote no log"
cmp "$work/log/omni.log" "$work/omni-log.log" || fail "omni-log's log differs from the controller's"
"$omni" report "$work/log/omni.log" "$work/omni-log.log" >"$work/report.out" 2>&1 || { cat "$work/report.out"; fail "omni report"; }
head -5 "$work/report.out"

# 3. omni-monitor --save: a 1200x900 PNG with four panels.
bash "$interop/run_with_graph.sh" "$omni" "$launch" 2 "$work/monitor" -- \
  sh -c "'$py' '$bin/omni-monitor' --save '$work/monitor.png' 2>'$work/monitor.err'" ||
  { cat "$work/monitor.err"; fail "omni-monitor run"; }
cat "$work/monitor.err"
grep -q "4 panels" "$work/monitor.err" || fail "omni-monitor did not draw four panels"
"$py" - "$work/monitor.png" <<'PY' || fail "monitor.png is not a 1200x900 PNG"
import sys
import matplotlib.image as mpimg
with open(sys.argv[1], "rb") as f:
    assert f.read(8) == b"\x89PNG\r\n\x1a\n", "not a PNG"
img = mpimg.imread(sys.argv[1])
print("monitor.png", img.shape)
assert img.shape[:2] == (900, 1200), img.shape
assert img[..., :3].std() > 0.05, "blank image"
PY
echo "python tools: echo, log, monitor ok"
