#!/usr/bin/env bash
# The local launcher: starts the same processes with the same environment as docker-compose.yml,
# on loopback. Used by the demo and the end-to-end tests.
#   deploy/launch.sh up [--replicas ik=N,path=M] [--port-base P]   (default port base 5600)
#   deploy/launch.sh down
# Ports: gateway P, ik P+1 (+10 per extra replica), sequencing P+2, path P+3 (+10 per replica).
# Environment overrides: CELLPLAN_BIN_DIR, CELLPLAN_RUN_DIR (pid and log files), CELLPLAN_PORT_BASE.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BIN="${CELLPLAN_BIN_DIR:-$ROOT/build/bin}"
RUN_DIR="${CELLPLAN_RUN_DIR:-$ROOT/.cache/run}"
PORT_BASE="${CELLPLAN_PORT_BASE:-5600}"
HEALTH_TIMEOUT_S="${CELLPLAN_HEALTH_TIMEOUT_S:-30}"

log() { printf '[launch] %s\n' "$*" >&2; }

start_proc() {  # name, then the command and its arguments
  local name="$1"; shift
  "$@" >"$RUN_DIR/$name.log" 2>&1 &
  echo $! >"$RUN_DIR/$name.pid"
  log "started $name (pid $!): $*"
}

wait_healthy() {  # endpoint, service name
  local endpoint="$1" service="$2" deadline=$((SECONDS + HEALTH_TIMEOUT_S))
  until "$BIN/cellplan" health "$endpoint" --service "$service" >/dev/null 2>&1; do
    if [ $SECONDS -ge $deadline ]; then
      log "$service at $endpoint not healthy after ${HEALTH_TIMEOUT_S}s; logs in $RUN_DIR"
      return 1
    fi
    sleep 0.1
  done
}

down() {
  [ -d "$RUN_DIR" ] || return 0
  local pids=()
  for f in "$RUN_DIR"/*.pid; do
    [ -e "$f" ] || continue
    local pid; pid="$(cat "$f")"
    if kill -0 "$pid" 2>/dev/null; then kill -TERM "$pid" 2>/dev/null || true; pids+=("$pid"); fi
    rm -f "$f"
  done
  # Services drain in-flight work on SIGTERM; give them a bounded time, then SIGKILL.
  local deadline=$((SECONDS + 10))
  for pid in "${pids[@]}"; do
    while kill -0 "$pid" 2>/dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.05; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  [ ${#pids[@]} -gt 0 ] && log "stopped ${#pids[@]} processes"
  return 0
}

up() {
  local ik_n=1 path_n=1
  while [ $# -gt 0 ]; do
    case "$1" in
      --replicas)
        IFS=',' read -ra specs <<<"$2"
        for s in "${specs[@]}"; do
          case "$s" in
            ik=*) ik_n="${s#ik=}" ;;
            path=*) path_n="${s#path=}" ;;
            *) log "--replicas: '$s' is not ik=N or path=N"; exit 2 ;;
          esac
        done
        shift 2 ;;
      --port-base) PORT_BASE="$2"; shift 2 ;;
      *) log "unknown argument '$1'"; exit 2 ;;
    esac
  done
  for n in "$ik_n" "$path_n"; do
    [[ "$n" =~ ^[1-9][0-9]?$ ]] || { log "--replicas: replica count '$n' must be 1..99"; exit 2; }
  done
  mkdir -p "$RUN_DIR"
  down
  # shellcheck source=cellplan.env
  set -a; source "$ROOT/deploy/cellplan.env"; set +a
  export CELLPLAN_PATH_CACHE_DIR="${CELLPLAN_PATH_CACHE_DIR_LOCAL:-$ROOT/.cache/roadmaps}"
  # Roadmaps of the demo cell are built (or loaded from the cache) at start-up, in the background.
  export CELLPLAN_PATH_WARM_CELL="${CELLPLAN_PATH_WARM_CELL:-$ROOT/deploy/demo/cell.yaml}"

  local ik_eps=() path_eps=() i
  for ((i = 0; i < ik_n; i++)); do
    local ep="tcp://127.0.0.1:$((PORT_BASE + 1 + 10 * i))"
    ik_eps+=("$ep")
    CELLPLAN_IK_ENDPOINT="$ep" start_proc "ik-$i" "$BIN/cellplan-ik"
  done
  local seq_ep="tcp://127.0.0.1:$((PORT_BASE + 2))"
  CELLPLAN_SEQ_ENDPOINT="$seq_ep" start_proc seq "$BIN/cellplan-seq"
  for ((i = 0; i < path_n; i++)); do
    local ep="tcp://127.0.0.1:$((PORT_BASE + 3 + 10 * i))"
    path_eps+=("$ep")
    CELLPLAN_PATH_ENDPOINT="$ep" start_proc "path-$i" "$BIN/cellplan-path"
  done
  local gw_ep="tcp://127.0.0.1:$PORT_BASE"
  local IFS=','
  CELLPLAN_GATEWAY_ENDPOINT="$gw_ep" \
  CELLPLAN_GATEWAY_IK_ENDPOINTS="${ik_eps[*]}" \
  CELLPLAN_GATEWAY_SEQ_ENDPOINTS="$seq_ep" \
  CELLPLAN_GATEWAY_PATH_ENDPOINTS="${path_eps[*]}" \
    start_proc gateway "$BIN/cellplan-gateway"
  unset IFS

  for ep in "${ik_eps[@]}"; do wait_healthy "$ep" cellplan.v1.IkService; done
  wait_healthy "$seq_ep" cellplan.v1.SequencingService
  for ep in "${path_eps[@]}"; do wait_healthy "$ep" cellplan.v1.PathService; done
  wait_healthy "$gw_ep" cellplan.v1.Gateway
  log "all healthy; gateway at $gw_ep (logs and pids in $RUN_DIR)"
}

case "${1:-}" in
  up) shift; up "$@" ;;
  down) down ;;
  *) echo "usage: $0 up [--replicas ik=N,path=M] [--port-base P] | down" >&2; exit 2 ;;
esac
