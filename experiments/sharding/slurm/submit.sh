#!/usr/bin/env bash
# Fits the shards of LIST (one path a line) on a Slurm cluster, one array task per shard, and
# queues the merge as a job that starts only when every task has succeeded:
#   bash submit.sh LIST FIT_DIR OUTPUT [FIT-OPTION...]
# Prints the two job ids. Paths in LIST, FIT_DIR and OUTPUT are seen by the nodes (a shared file
# system); sbatch options (partition, account) come from SBATCH_* variables or a site's defaults.
set -euo pipefail
[ $# -ge 3 ] || { echo "submit.sh: usage: submit.sh LIST FIT_DIR OUTPUT [FIT-OPTION...]" >&2; exit 2; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
list=$1 fit_dir=$2 output=$3
shift 3
count=$(grep -c . "$list" || true)
[ "$count" -gt 0 ] || { echo "submit.sh: error: $list names no shard" >&2; exit 2; }
fits=$(sbatch --parsable --array="0-$((count - 1))" "$here/fit-shard.sbatch" "$list" "$fit_dir" "$@")
fits=${fits%%;*}  # --parsable prints "jobid" or "jobid;cluster"
merge=$(sbatch --parsable --dependency="afterok:$fits" --kill-on-invalid-dep=yes \
  --export="ALL,MERGE_JQ=$here/../merge-dmps.jq" "$here/merge.sbatch" "$list" "$fit_dir" "$output")
echo "fits: job array $fits ($count tasks); merge: job ${merge%%;*} after them"
