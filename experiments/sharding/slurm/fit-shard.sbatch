#!/usr/bin/env bash
# One task of a Slurm job array: fits the shard on line SLURM_ARRAY_TASK_ID + 1 of LIST into
# FIT_DIR/<shard name>.json (through a temporary file, so a failed task leaves no DMP file).
#   sbatch --array=0-$((N - 1)) fit-shard.sbatch LIST FIT_DIR [FIT-OPTION...]
# (submit.sh does this and queues the merge after it). CDMP_FIT names cdmp-fit (default: the one
# on the node's PATH). Outside Slurm, SLURM_ARRAY_TASK_ID=K bash fit-shard.sbatch ... runs task K.
#SBATCH --job-name=cdmp-fit
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --output=cdmp-fit-%A_%a.log
set -euo pipefail
[ $# -ge 2 ] || { echo "fit-shard.sbatch: usage: fit-shard.sbatch LIST FIT_DIR [FIT-OPTION...]" >&2; exit 2; }
list=$1 fit_dir=$2
shift 2
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] ||
  { echo "fit-shard.sbatch: error: not a task of a job array (sbatch --array)" >&2; exit 2; }
shard=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" "$list")
[ -n "$shard" ] || { echo "fit-shard.sbatch: error: $list has no line $((SLURM_ARRAY_TASK_ID + 1))" >&2; exit 2; }
name=$(basename "${shard%.*}")
mkdir -p "$fit_dir"
"${CDMP_FIT:-cdmp-fit}" "$shard" "$@" -o "$fit_dir/$name.json"
