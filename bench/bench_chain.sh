#!/usr/bin/env bash
# Benchmark: the whole chain per patient in spine-batch (bend both sides,
# personalise, personalised bends, avatar, IK over a 6,000-frame trial,
# score), on N phantom patients, at --jobs 1 and --jobs 2: wall time of each
# step (median over the patients, from summary.json) and patients/hour; then
# what the discover step adds, on 2 of them.
#   bash bench/bench_chain.sh [BUILD_DIR] [N]
# The trial: each phantom's 401-frame lateral-bending trial (100 Hz, one
# left-right cycle that starts and ends upright) repeated 15 times, frames
# and times renumbered: 6,000 frames, 60 s.
set -euo pipefail
build=$(realpath "${1:-build}")
n=${2:-6}
work=$(mktemp -d /tmp/libspine-bench-chain-XXXXXX)
trap 'rm -rf "$work"' EXIT
"$build/tools/spine-phantom" cohort --n "$n" --seed 8100 --out "$work/cohort" 2>/dev/null
for dir in "$work"/cohort/*/; do
  trc="$dir/trials/lateral_bending.trc"
  awk -F'\t' -v OFS='\t' -v reps=15 '
    NR <= 5 { head[NR] = $0; next }
    $0 == "" { next }
    { rows[++m] = $0 }
    END {
      total = reps * (m - 1) + 1
      print head[1]; print head[2]
      split(head[3], h, "\t"); h[3] = total; h[8] = total
      line = h[1]; for (i = 2; i <= 8; ++i) line = line "\t" h[i]; print line
      print head[4]; print head[5]
      f = 0
      for (r = 0; r < reps; ++r) {
        for (k = (r == 0 ? 1 : 2); k <= m; ++k) {
          split(rows[k], c, "\t"); ++f
          c[1] = f; c[2] = (f - 1) / 100
          line = c[1]; for (i = 2; i <= length(c); ++i) line = line "\t" c[i]; print line
        }
      }
    }' "$trc" > "$trc.long"
  mv "$trc.long" "$trc"
done
tail -n +2 "$work/cohort/manifest.csv" | awk -F, 'BEGIN {print "patient_id,patient_dir"} {print $1",cohort/"$2}' \
  > "$work/manifest.csv"
frames=$(awk -F'\t' 'NR == 3 {print $3}' "$work"/cohort/*/trials/lateral_bending.trc | head -1)
echo "$n phantom patients, trial of $frames frames each"
declare -A rate
for jobs in 1 2; do
  start=$(date +%s.%N)
  "$build/tools/spine-batch" "$work/manifest.csv" --out "$work/out-$jobs" --jobs "$jobs" --quiet 2>/dev/null
  end=$(date +%s.%N)
  rate[$jobs]=$(awk -v n="$n" -v a="$start" -v b="$end" 'BEGIN {print n * 3600 / (b - a)}')
  awk -v j="$jobs" -v n="$n" -v a="$start" -v b="$end" -v r="${rate[$jobs]}" \
    'BEGIN {printf "jobs %d: %d patients in %.1f s = %.0f patients/hour\n", j, n, b - a, r}'
  python3 - "$work/out-$jobs/summary.json" <<'PY'
import json, statistics, sys
patients = json.load(open(sys.argv[1]))["patients"]
steps = ["bend", "personalize", "avatar", "ik", "score"]
cells = []
for s in steps:
    v = [p["step_seconds"][s] for p in patients if s in p.get("step_seconds", {})]
    cells.append(f"{s} {statistics.median(v):.2f} s" if v else f"{s} -")
total = statistics.median(p["seconds"] for p in patients)
print("  median per patient: " + ", ".join(cells) + f"; whole patient {total:.2f} s")
fps = [p["numbers"]["ik_frames_per_s"] for p in patients if "ik_frames_per_s" in p["numbers"]]
print(f"  IK {statistics.median(fps):.0f} frames/s (median)")
PY
done
awk -v a="${rate[1]}" -v b="${rate[2]}" 'BEGIN {printf "ratio jobs 2 / jobs 1: %.2f\n", b / a}'
head -3 "$work/manifest.csv" > "$work/manifest2.csv"
start=$(date +%s.%N)
"$build/tools/spine-batch" "$work/manifest2.csv" --out "$work/out-discover" --steps discover --quiet 2>/dev/null
end=$(date +%s.%N)
awk -v a="$start" -v b="$end" 'BEGIN {printf "discover alone: %.1f s per patient (2 patients, --jobs 1)\n", (b - a) / 2}'
echo "(machine load during the run: $(cut -d' ' -f1-3 /proc/loadavg))"
