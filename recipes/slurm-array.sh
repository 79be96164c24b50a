#!/usr/bin/env bash
# One rngharness run as a Slurm job array of 64 shards, merged by a job that waits for them.
#
#   sbatch recipes/slurm-array.sh --profile deep xoshiro256++
#
# Every task runs shard $SLURM_ARRAY_TASK_ID of 64 and writes shards/shard-ID.json in the
# submission directory (a file system every node shares). The merge is submitted by the
# first task, to start when the whole array has ended (afterany: a shard that could not do
# its job leaves no complete report, and merge names the missing one); its report is
# merged.json and its exit status the run's. Change --array and SHARDS together.
#SBATCH --job-name=rngharness
#SBATCH --array=0-63
#SBATCH --cpus-per-task=1
#SBATCH --output=shards/slurm-%A_%a.log
set -euo pipefail
SHARDS=64
bin=${RNGHARNESS:-rngharness}
mkdir -p shards
if [ "$SLURM_ARRAY_TASK_ID" -eq 0 ]; then
  files=$(for i in $(seq 0 $((SHARDS - 1))); do printf 'shards/shard-%d.json ' "$i"; done)
  sbatch --job-name=rngharness-merge --dependency="afterany:$SLURM_ARRAY_JOB_ID" \
    --output=merged.log --wrap "$bin merge $files --json merged.json"
fi
exec "$bin" run "$@" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --json "shards/shard-$SLURM_ARRAY_TASK_ID.json" -q
