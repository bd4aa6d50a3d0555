#!/usr/bin/env bash
# README command (a): install what is needed, build, and run the main job on
# the bundled example patient, tool by tool, then as a one-patient cohort.
# Results go to ./out/phantom01/ and ./out/cohort/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
T=./build/tools
PATIENT=share/examples/phantom01
OUT=out/phantom01
mkdir -p "$OUT"
# 1. Bend Table 1's model to each film; personalise the segment factors to
#    the films; bend the personalised model.
for side in left right; do
  $T/spine-bend "$PATIENT" --side "$side" --out "$OUT/bend-$side" --snapshot
done
$T/spine-personalize "$PATIENT" --out "$OUT/personalize" --snapshot
for side in left right; do
  $T/spine-bend "$PATIENT" --side "$side" --model "$OUT/personalize" \
    --out "$OUT/bend-personalised-$side" --snapshot
done
# 2. The avatar from the surface scan and X-ray markers, driven by the
#    lateral-bending marker trial (regularised marker IK).
$T/spine-avatar "$PATIENT" --out "$OUT/avatar" --snapshot
$T/spine-ik "$OUT/avatar/avatar.json" --markers "$PATIENT/trials/lateral_bending.trc" \
  --out "$OUT/ik" --snapshot
# 3. Scored against the patient's own bending reconstructions: the IK at the
#    frame matched to each film, and the personalised bend.
for side in left right; do
  $T/spine-score "$OUT/ik" --reference "$PATIENT/bending/${side}_reconstruction.csv" \
    --out "$OUT/score-ik-$side" --snapshot
  $T/spine-score "$OUT/bend-personalised-$side" \
    --reference "$PATIENT/bending/${side}_reconstruction.csv" \
    --out "$OUT/score-bend-personalised-$side" --snapshot
done
# 4. Where model and films disagree: the missing-effect search.
$T/spine-discover "$PATIENT" --out "$OUT/discover" --snapshot
# 5. A saved result drawn again, from another view.
$T/spine-render "$OUT/bend-personalised-left" --view perspective \
  --out "$OUT/bend-personalised-left-perspective.png" --overwrite
# 6. The same chain as a cohort of one: spine-batch, its cohort table and the
#    patient's one-page summary (out/cohort/patients/phantom01/summary.pdf).
mkdir -p out
printf 'patient_id,patient_dir\nphantom01,../%s\n' "$PATIENT" > out/manifest.csv
$T/spine-batch out/manifest.csv --out out/cohort --quiet \
  --steps bend,personalize,avatar,ik,score,discover,render
echo
echo "Results in $OUT:"
find "$OUT" -type f | sort
echo
echo "Cohort table (mean ± SD over patients, the papers' layout): out/cohort/cohort.md;"
echo "one row per patient: out/cohort/summary.csv"
