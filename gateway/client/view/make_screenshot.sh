#!/usr/bin/env bash
# Regenerates the README's viewer screenshot: plans a 10-workpiece demo task (plus one workpiece out
# of reach) through the real services, writes the page with `cellplan view`, and screenshots it in
# headless Chromium at 40 % of the plan.
#   gateway/client/view/make_screenshot.sh [OUT.png]   (default: gateway/client/view/screenshot.png)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BIN="${CELLPLAN_BIN_DIR:-$ROOT/build/bin}"
OUT="${1:-$ROOT/gateway/client/view/screenshot.png}"
TMP="$(mktemp -d)"
export CELLPLAN_RUN_DIR="$TMP/run" CELLPLAN_PORT_BASE="${CELLPLAN_SCREENSHOT_PORT:-6870}"
trap '"$ROOT/deploy/launch.sh" down >/dev/null 2>&1; rm -rf "$TMP"' EXIT
"$ROOT/deploy/launch.sh" up >"$TMP/launch.log" 2>&1

CELL="$ROOT/deploy/demo/cell.yaml"
"$BIN/cellplan" gen-task --workpieces 10 --seed 1 --format yaml >"$TMP/task.yaml"
cat >>"$TMP/task.yaml" <<'YAML'
  - id: out_of_reach
    symmetry: 1
    grasp_poses:
      - [1, 0, 0, 0.95, 0, -1, 0, -0.5, 0, 0, -1, 0.01, 0, 0, 0, 1]
    putaway_poses:
      - [1, 0, 0, 0.35, 0, -1, 0, 0.2, 0, 0, -1, 0.06, 0, 0, 0, 1]
YAML
set +e
"$BIN/cellplan" plan --cell "$CELL" --task "$TMP/task.yaml" --out "$TMP/plan.json" \
  --gateway "tcp://127.0.0.1:$CELLPLAN_PORT_BASE" >/dev/null
rc=$?
set -e
[ $rc -eq 0 ] || [ $rc -eq 3 ] || { echo "planning failed ($rc)" >&2; exit 1; }
"$BIN/cellplan" view "$TMP/plan.json" --cell "$CELL" --task "$TMP/task.yaml" -o "$TMP/plan.html"
python3 "$ROOT/tests/e2e/viewer/render_viewer.py" --html "$TMP/plan.html" --screenshot "$OUT" --at 0.4 \
  --width 1500 --height 950 >"$TMP/report.json"
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); sys.exit('page errors: %s' % r['errors'] if r['errors'] else 0)" "$TMP/report.json"
echo "wrote $OUT" >&2
