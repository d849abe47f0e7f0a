#!/usr/bin/env bash
# cellplan's one entry point: install what is missing, build, test, run the demo, launch services.
#   ./cellplan.sh demo | test | tsan | build | up [--replicas ik=2,path=3] | down | bench [--quick] | fuzz
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD="$ROOT/build"
BIN="$BUILD/bin"
RUN_DIR="${CELLPLAN_RUN_DIR:-$ROOT/.cache/run}"

# Debian 12 packages the build, the tests and the demo need (libjs-three: three.js for the viewer
# page, embedded at build time; chromium: the viewer's e2e test renders the page headless).
PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  protobuf-compiler libprotobuf-dev
  libzmq3-dev cppzmq-dev
  libeigen3-dev libfcl-dev libompl-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libboost-program-options-dev
  libspdlog-dev libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libassimp-dev liburdfdom-dev libqhull-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-yaml
  libjs-three chromium
)

log() { printf '[cellplan] %s\n' "$*" >&2; }

install_deps() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  log "installing missing Debian packages: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

build() {
  install_deps
  cd "$ROOT"
  if [ ! -f "$BUILD/CMakeCache.txt" ]; then
    cmake --preset release >/dev/null
  fi
  local jobs
  jobs="$(nproc)"
  cmake --build --preset release -j "$jobs"
}

run_tests() {
  build
  cd "$ROOT"
  # Every label: unit, contract, e2e. The exit code is ctest's.
  ctest --test-dir "$BUILD" --output-on-failure -j "$(nproc)" "$@"
}

# The threaded code under ThreadSanitizer: the task pool, the gateway's orchestrator and stages,
# and the RPC client/server. Only these targets are built (build-tsan/), and each test program
# runs on its own; any race report fails it.
TSAN_TESTS=(task_pool_test gateway_orchestrator_test gateway_stage_test rpc_envelope_test
  rpc_client_server_test)
run_tsan() {
  install_deps
  cd "$ROOT"
  if [ ! -f "$ROOT/build-tsan/CMakeCache.txt" ]; then
    cmake --preset tsan >/dev/null
  fi
  local start=$SECONDS
  cmake --build --preset tsan -j "$(nproc)" --target "${TSAN_TESTS[@]}"
  local built=$SECONDS
  local t
  for t in "${TSAN_TESTS[@]}"; do
    log "tsan: $t"
    TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$ROOT/tests/tsan_suppressions.txt ${TSAN_OPTIONS:-}" \
      "$ROOT/build-tsan/bin/$t" --gtest_brief=1
  done
  log "tsan: built in $((built - start)) s, ran in $((SECONDS - built)) s"
}

case "${1:-}" in
  build) build ;;
  test) shift; run_tests "$@" ;;
  tsan) run_tsan ;;
  up) shift; build; exec "$ROOT/deploy/launch.sh" up "$@" ;;
  down) exec "$ROOT/deploy/launch.sh" down ;;
  demo) shift; build; exec "$ROOT/deploy/demo/run_demo.sh" "$@" ;;
  bench) shift; build; exec "$ROOT/tests/bench/run_bench.sh" "$@" ;;
  fuzz) shift; install_deps; exec "$ROOT/tests/fuzz/run_fuzz.sh" "$@" ;;
  *)
    cat >&2 <<USAGE
usage: ./cellplan.sh <command>
  demo                      install, build, start the services, plan a 10-workpiece demo task, stop
  test                      install, build, run every test (ctest labels unit, contract, e2e)
  tsan                      build the threaded code's tests with ThreadSanitizer (build-tsan/), run them
  build                     install missing Debian packages and build the Release preset (build/bin/)
  up [--replicas ik=N,path=M]  start the services and the gateway on loopback (like docker compose)
  down                      stop what 'up' started
  bench [--quick]           run the benchmarks and regenerate tests/bench/REPORT.md
  fuzz [--seconds N]        run the libFuzzer targets for a bounded time
USAGE
    exit 2 ;;
esac
