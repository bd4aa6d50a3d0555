#!/usr/bin/env bash
# Benchmark: patients per minute of spine-batch (--steps bend,personalize) on a
# 100-patient phantom cohort at --jobs 1 and --jobs 2, and their ratio.
#   bash bench/bench_batch.sh [BUILD_DIR] [N]
set -euo pipefail
build=$(realpath "${1:-build}")
n=${2:-100}
work=$(mktemp -d /tmp/libspine-bench-batch-XXXXXX)
trap 'rm -rf "$work"' EXIT
"$build/tools/spine-phantom" cohort --n "$n" --seed 8000 --out "$work/cohort" 2>/dev/null
tail -n +2 "$work/cohort/manifest.csv" | awk -F, 'BEGIN {print "patient_id,patient_dir"} {print $1",cohort/"$2}' \
  > "$work/manifest.csv"
declare -A rate
for jobs in 1 2; do
  start=$(date +%s.%N)
  "$build/tools/spine-batch" "$work/manifest.csv" --out "$work/out-$jobs" --jobs "$jobs" --steps bend,personalize --quiet 2>/dev/null
  end=$(date +%s.%N)
  rate[$jobs]=$(awk -v n="$n" -v a="$start" -v b="$end" 'BEGIN {print n * 60 / (b - a)}')
  awk -v j="$jobs" -v n="$n" -v a="$start" -v b="$end" -v r="${rate[$jobs]}" \
    'BEGIN {printf "jobs %d: %d patients in %.1f s = %.0f patients/min\n", j, n, b - a, r}'
done
awk -v a="${rate[1]}" -v b="${rate[2]}" 'BEGIN {printf "ratio jobs 2 / jobs 1: %.2f\n", b / a}'
echo "(machine load during the run: $(cut -d' ' -f1-3 /proc/loadavg))"
