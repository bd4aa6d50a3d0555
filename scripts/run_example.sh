#!/usr/bin/env bash
# README command (a): install what is needed, build, and run the main job on
# the bundled example patient. Results go to ./out/example01/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
PATIENT=share/examples/phantom01
OUT=out/phantom01
mkdir -p "$OUT"
for side in left right; do
  ./build/tools/spine-bend "$PATIENT" --side "$side" --out "$OUT/bend-$side" --snapshot
done
./build/tools/spine-personalize "$PATIENT" --out "$OUT/personalize" --snapshot
./build/tools/spine-discover "$PATIENT" --out "$OUT/discover" --snapshot
# Avatar from the surface scan and X-ray markers, then the lateral-bending
# marker trial through regularised marker IK.
./build/tools/spine-avatar "$PATIENT" --out "$OUT/avatar" --snapshot
./build/tools/spine-ik "$OUT/avatar/avatar.json" --markers "$PATIENT/trials/lateral_bending.trc" \
  --out "$OUT/ik" --snapshot
for side in left right; do
  # The simulated bending scored against the phantom's hidden truth.
  ./build/tools/spine-score "$OUT/bend-$side" --reference "$PATIENT" --side "$side" --out "$OUT/score-$side" --snapshot
done
echo
echo "Results in $OUT:"
find "$OUT" -type f | sort
