#!/usr/bin/env bash
# Slurm task: the cohort search over a whole manifest, after the array job
# of spine_batch_array.sbatch has processed every shard.
#   jid=$(sbatch --parsable --array=1-N spine_batch_array.sbatch MANIFEST OUT_DIR)
#   sbatch --dependency=afterany:$jid spine_cohort_discover.sbatch MANIFEST COHORT_OUT_DIR \
#     [spine-discover options, e.g. --folds 5 --candidate sagittal_stiffness]
# afterany: a failed patient does not stop the cohort search, which leaves
# out (and names) any patient it cannot read.
#SBATCH --job-name=spine-cohort-discover
#SBATCH --cpus-per-task=2
#SBATCH --output=spine-cohort-discover-%j.log
set -euo pipefail
manifest=$1
out=$2
shift 2
: "${SPINE_DISCOVER:=spine-discover}"
# The patients are fitted on the task's CPUs (raise --cpus-per-task for a
# large cohort; the result does not depend on the count).
exec "$SPINE_DISCOVER" --cohort "$manifest" --out "$out" --snapshot \
  --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
