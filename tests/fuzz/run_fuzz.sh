#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each for a
# bounded time. New crashing inputs land in tests/fuzz/corpus/<target>/ as crash-*: commit them
# with the fix, and fuzz_regression_test replays them in every ordinary test run.
#   tests/fuzz/run_fuzz.sh [--seconds N] [--target NAME]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
SECONDS_PER_TARGET=30
ONLY=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_PER_TARGET="$2"; shift 2 ;;
    --target) ONLY="$2"; shift 2 ;;
    *) echo "usage: $0 [--seconds N] [--target NAME]" >&2; exit 2 ;;
  esac
done

if ! command -v clang++ >/dev/null || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "ok installed"; then
  echo "[fuzz] installing clang and its fuzzer runtime" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi

BUILD="$ROOT/build-fuzz"
SAN="-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -g -O1"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCELLPLAN_FUZZ=ON -DCELLPLAN_BUILD_BENCH=OFF >/dev/null
targets=(rpc_envelope ik_request sequence_request path_request plan_request task_file cell_file)
[ -n "$ONLY" ] && targets=("$ONLY")
cmake --build "$BUILD" --target "${targets[@]/#/fuzz_}"

failed=0
for t in "${targets[@]}"; do
  corpus="$BUILD/corpus/$t"
  mkdir -p "$corpus"
  echo "[fuzz] $t for ${SECONDS_PER_TARGET}s" >&2
  if ! "$BUILD/bin/fuzz_$t" "$corpus" "$ROOT/tests/fuzz/corpus/$t" \
      -max_total_time="$SECONDS_PER_TARGET" -max_len=65536 -rss_limit_mb=4096 -timeout=10 \
      -artifact_prefix="$ROOT/tests/fuzz/corpus/$t/crash-" -print_final_stats=1 2>"$BUILD/$t.log"; then
    echo "[fuzz] $t FOUND A FAILURE; input saved under tests/fuzz/corpus/$t/ (log $BUILD/$t.log)" >&2
    failed=1
  else
    tail -n 3 "$BUILD/$t.log" >&2
  fi
done
exit $failed
