#!/usr/bin/env bash
# A Slurm job array over a study: each array task tracks its shard of the
# list, two inputs at once on its two cores, into one shared output folder.
#   sbatch --array=0-15 docs/slurm_facetrack.sh study.txt /shared/out
# Resubmitting the same array after a failure or a time-out redoes only the
# inputs that are not complete (--resume). Each task writes
# summary_<K>_of_<N>.csv; `cat out/summary_*_of_*.csv` joins them (one header
# per file: drop the repeated ones with `awk 'FNR > 1 || NR == 1'`).
#SBATCH --job-name=facetrack
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --output=facetrack_%A_%a.out
set -euo pipefail
list=${1:?usage: sbatch --array=0-N docs/slurm_facetrack.sh LIST OUT_DIR}
out=${2:?usage: sbatch --array=0-N docs/slurm_facetrack.sh LIST OUT_DIR}
tasks=${SLURM_ARRAY_TASK_COUNT:?run this as a job array (sbatch --array=...)}
# SLURM_ARRAY_TASK_MIN lets --array=1-16 work as well as --array=0-15.
shard=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
exec "${FACETRACK_BIN:-build/bin}/facetrack-track" --input_list="$list" --out_dir="$out" \
  --jobs="${SLURM_CPUS_PER_TASK:-2}" --resume --shard="$shard/$tasks" --progress=false
