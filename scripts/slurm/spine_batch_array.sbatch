#!/usr/bin/env bash
# Slurm array job: shard i of n of a spine-batch manifest per array task.
#   sbatch --array=1-N spine_batch_array.sbatch MANIFEST OUT_DIR [STEPS]
# Then: spine-batch merge --out OUT_DIR OUT_DIR/summary-shard-*-of-N.json
#SBATCH --job-name=spine-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=spine-batch-%A_%a.log
set -euo pipefail
manifest=$1
out=$2
steps=${3:-bend,personalize}
: "${SPINE_BATCH:=spine-batch}"
exec "$SPINE_BATCH" "$manifest" --out "$out" --steps "$steps" --quiet \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}"
