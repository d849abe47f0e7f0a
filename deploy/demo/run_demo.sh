#!/usr/bin/env bash
# The demo: start every service on loopback, plan a 10-workpiece task in the demo cell through the
# real processes, print the summary, write plan.json and plan.script, stop everything it started.
#   deploy/demo/run_demo.sh [--workpieces N] [--seed S] [--out DIR]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${CELLPLAN_BIN_DIR:-$ROOT/build/bin}"
N=10 SEED=1 OUT="$PWD"
while [ $# -gt 0 ]; do
  case "$1" in
    --workpieces) N="$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    *) echo "usage: $0 [--workpieces N] [--seed S] [--out DIR]" >&2; exit 2 ;;
  esac
done
mkdir -p "$OUT"

export CELLPLAN_RUN_DIR="${CELLPLAN_RUN_DIR:-$ROOT/.cache/demo-run}"
trap '"$ROOT/deploy/launch.sh" down' EXIT
"$ROOT/deploy/launch.sh" up

TASK="$OUT/demo_task.yaml"
"$BIN/cellplan" gen-task --workpieces "$N" --seed "$SEED" --format yaml >"$TASK"
echo "[demo] planning $N workpieces ($TASK) in deploy/demo/cell.yaml"
set +e
"$BIN/cellplan" plan --cell "$ROOT/deploy/demo/cell.yaml" --task "$TASK" \
  --out "$OUT/plan.json" --urscript "$OUT/plan.script" \
  --gateway "tcp://127.0.0.1:${CELLPLAN_PORT_BASE:-5600}"
rc=$?
set -e
[ $rc -eq 0 ] && echo "[demo] wrote $OUT/plan.json and $OUT/plan.script"
exit $rc
