#!/usr/bin/env bash
# A sweep on a Slurm cluster: one array task per shard, each resumable, then one merge.
#
#   sbatch --array=1-16 examples/slurm_sweep.sh SWEEP.toml OUT
#   sbatch --dependency=afterok:<the array's job id> examples/slurm_sweep.sh --merge OUT
#
# Task K of N runs the runs with run % N == K - 1 into OUT/shard-K-of-N, on the task's
# CPUs. A task that is preempted or requeued continues where it stopped. The merge checks
# that no shard is missing or doubled and writes OUT/results.parquet and OUT/results.csv,
# byte-identical to the sweep run on one machine. Set OACA to the binary if it is not on
# PATH (for example OACA=$PWD/target/release/oaca).
#SBATCH --job-name=oaca-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=oaca-sweep-%A_%a.log
set -euo pipefail
oaca=${OACA:-oaca}

if [ "${1:-}" = "--merge" ]; then
  out=${2:?usage: slurm_sweep.sh --merge OUT}
  exec "$oaca" sweep merge "$out" "$out"/shard-*-of-*
fi

sweep=${1:?usage: sbatch --array=1-N slurm_sweep.sh SWEEP.toml OUT}
out=${2:?usage: sbatch --array=1-N slurm_sweep.sh SWEEP.toml OUT}
k=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}
n=${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}
if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] || [ "${SLURM_ARRAY_TASK_MAX:-$n}" != "$n" ]; then
  echo "the array must be 1-N, one task per shard (got ${SLURM_ARRAY_TASK_MIN}-${SLURM_ARRAY_TASK_MAX})" >&2
  exit 2
fi
exec "$oaca" sweep run "$sweep" --out "$out/shard-$k-of-$n" --shard "$k/$n" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}"
