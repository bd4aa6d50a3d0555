#!/usr/bin/env bash
# Builds libspine, the tools and the tests with sanitizers in build-asan
# (-DLIBSPINE_SANITIZE=address,undefined, GCC by default; NDEBUG stays
# stripped) and runs the whole ctest suite under them: the first error of
# AddressSanitizer, UndefinedBehaviorSanitizer or LeakSanitizer fails the
# test, with a stack trace. Leaks of third-party libraries are suppressed
# in scripts/lsan.supp, each with its reason. Prints the build and test
# durations. docs/reliability.md.
#
# Usage: scripts/sanitize.sh [extra ctest args, e.g. -R Csv]
# Environment: SANITIZE_BUILD_DIR (build-asan), SANITIZERS
# (address,undefined), SANITIZE_JOBS (2).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SANITIZE_BUILD_DIR:-$root/build-asan}
sanitizers=${SANITIZERS:-address,undefined}
jobs=${SANITIZE_JOBS:-2}

launcher=()
if command -v ccache > /dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
mkdir -p "$build"
start=$(date +%s)
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIBSPINE_WERROR=ON \
  -DLIBSPINE_SANITIZE="$sanitizers" "${launcher[@]}" > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
nice -n 10 cmake --build "$build" -j "$jobs" > "$build/build.log" 2>&1 ||
  { grep -E 'error|warning' "$build/build.log" | head -n 40; tail -n 20 "$build/build.log"; exit 1; }
built=$(date +%s)
echo "sanitize: build ($sanitizers) took $((built - start)) s (log in $build/build.log)"

export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp:print_suppressions=0}
status=0
(cd "$build" && nice -n 10 ctest -j "$jobs" --timeout 1800 --output-on-failure "$@") \
  > "$build/ctest.log" 2>&1 || status=$?
done_at=$(date +%s)
grep -E '^[0-9]+% tests passed|tests failed|\*\*\*Failed|Failed  |Timeout|Not Run|Total Test time' \
  "$build/ctest.log" || true
echo "sanitize: ctest took $((done_at - built)) s (log in $build/ctest.log), exit code $status"
exit "$status"
