#!/usr/bin/env bash
# Benchmark: spine-trial convert (C3D -> TRC) and spine-trial info on a
# generated 10-minute 100 Hz C3D trial of 60 markers (60,000 frames, Intel
# floats, bench_c3d), in MB/s of C3D read, against `cp` of the same file
# timed in the same run as the yardstick; prints the ratios. Best of RUNS.
#   bash bench/bench_trial.sh [BUILD_DIR] [RUNS=3]
set -euo pipefail
build=$(realpath "${1:-build}")
runs=${2:-3}
work=$(mktemp -d /tmp/libspine-bench-trial-XXXXXX)
trap 'rm -rf "$work"' EXIT
"$build/bench/bench_c3d" "$work/trial.c3d" 60 60000 100
bytes=$(stat -c %s "$work/trial.c3d")

# best SECONDS of running "$@" RUNS times (output files removed between runs)
best() {
  local best_s=""
  for _ in $(seq "$runs"); do
    rm -f "$work/copy.c3d" "$work/trial.trc"
    sync
    local start end s
    start=$(date +%s.%N)
    "$@" > /dev/null 2>&1
    end=$(date +%s.%N)
    s=$(awk -v a="$start" -v b="$end" 'BEGIN {print b - a}')
    if [ -z "$best_s" ] || awk -v s="$s" -v b="$best_s" 'BEGIN {exit !(s < b)}'; then best_s=$s; fi
  done
  echo "$best_s"
}
cp_s=$(best cp "$work/trial.c3d" "$work/copy.c3d")
convert_s=$(best "$build/tools/spine-trial" convert "$work/trial.c3d" "$work/trial.trc")
info_s=$(best "$build/tools/spine-trial" info "$work/trial.c3d")
"$build/tools/spine-trial" convert "$work/trial.c3d" "$work/trial.trc" 2> /dev/null
trc_bytes=$(stat -c %s "$work/trial.trc")
awk -v n="$bytes" -v t="$trc_bytes" -v c="$cp_s" -v v="$convert_s" -v i="$info_s" 'BEGIN {
  mb = n / 1e6
  printf "C3D: %.1f MB (60 markers, 60000 frames, floats); TRC written: %.1f MB\n", mb, t / 1e6
  printf "cp:                   %6.3f s  %8.1f MB/s\n", c, mb / c
  printf "spine-trial info:     %6.3f s  %8.1f MB/s  (%.1f x the time of cp)\n", i, mb / i, i / c
  printf "spine-trial convert:  %6.3f s  %8.1f MB/s  (%.1f x the time of cp)\n", v, mb / v, v / c
}'
echo "(best of $runs runs; machine load: $(cut -d' ' -f1-3 /proc/loadavg))"
