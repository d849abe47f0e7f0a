#!/usr/bin/env bash
# The viewer page of the hard case, a 40-workpiece plan in the demo cell: its size, and how long it
# takes headless Chromium (SwiftShader WebGL, no GPU) to open it, from navigation until the scene,
# the lists and the charts are drawn. Prints a markdown table (tests/bench/run_bench.sh).
#   tests/bench/viewer/viewer_bench.sh [--quick]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BIN="${CELLPLAN_BIN_DIR:-$ROOT/build/bin}"
RUNS=5
[ "${1:-}" = "--quick" ] && RUNS=3
TMP="$(mktemp -d)"
export CELLPLAN_RUN_DIR="$TMP/run" CELLPLAN_PORT_BASE="${CELLPLAN_VIEWER_BENCH_PORT:-6850}"
trap '"$ROOT/deploy/launch.sh" down >/dev/null 2>&1; rm -rf "$TMP"' EXIT
"$ROOT/deploy/launch.sh" up >"$TMP/launch.log" 2>&1

rows=""
for n in 10 40; do
  "$BIN/cellplan" gen-task --workpieces "$n" --seed 7 --format yaml >"$TMP/task$n.yaml"
  "$BIN/cellplan" plan --cell "$ROOT/deploy/demo/cell.yaml" --task "$TMP/task$n.yaml" --out "$TMP/plan$n.json" \
    --view "$TMP/plan$n.html" --gateway "tcp://127.0.0.1:$CELLPLAN_PORT_BASE" >/dev/null 2>&1
  python3 "$ROOT/tests/e2e/viewer/render_viewer.py" --html "$TMP/plan$n.html" --repeat "$RUNS" >"$TMP/r$n.json"
  rows+="$(python3 - "$TMP/r$n.json" "$TMP/plan$n.json" "$n" <<'PY'
import json, statistics, sys
r = json.load(open(sys.argv[1])); plan = json.load(open(sys.argv[2])); n = sys.argv[3]
opens = r["opens"]
# The first open is cold (fresh profile, shaders compiled for the first time); the rest warm.
wall = [o["wall_ms"] for o in opens]
ready = [o["load_ms"] for o in opens]
cpu = [o["phases_ms"]["chromium_cpu_ms"] for o in opens]
print("| %s | %d | %.1f s | %.2f MB | %.0f ms | %.0f ms | %.0f ms | %.0f ms | %.0f ms | %s |" % (
    n, len(plan["segments"]), r.get("duration_s", 0), r["html_bytes"] / 1e6, wall[0],
    statistics.median(ready), statistics.median(wall), max(wall), statistics.median(cpu),
    "none" if not r["errors"] else "%d" % len(r["errors"])))
PY
)
"
done
echo "| workpieces | segments | plan time | HTML size | first open (cold) | median: drawn | median: open | max open | median Chromium CPU | console errors |"
echo "|---|---|---|---|---|---|---|---|---|---|"
printf '%s' "$rows"
echo
echo "$RUNS opens each. Open = wall clock in the DevTools client from Page.navigate until the page answers"
echo "that it is ready (the main thread free again after drawing); drawn = the page's own clock from"
echo "navigation start until the scene, the lists and the charts are drawn; Chromium CPU = user + system"
echo "time of all Chromium processes during one open (SwiftShader renders WebGL on the CPU)."
echo "Headless Chromium $(chromium --version 2>/dev/null | awk '{print $2}'), SwiftShader WebGL; load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)."
