#!/usr/bin/env bash
# The merge after a job array of fit-shard.sbatch: the DMP files of the shards of LIST, in the
# order of LIST, merged by merge-dmps.jq into OUTPUT (written through a temporary file).
#   sbatch --dependency=afterok:JOBID merge.sbatch LIST FIT_DIR OUTPUT
# MERGE_JQ names merge-dmps.jq (default: the one beside this script's folder; under sbatch the
# script runs from a copy, so submit.sh passes it).
#SBATCH --job-name=cdmp-merge
#SBATCH --ntasks=1
#SBATCH --mem=1G
#SBATCH --time=00:10:00
#SBATCH --output=cdmp-merge-%j.log
set -euo pipefail
[ $# -eq 3 ] || { echo "merge.sbatch: usage: merge.sbatch LIST FIT_DIR OUTPUT" >&2; exit 2; }
list=$1 fit_dir=$2 output=$3
merge_jq=${MERGE_JQ:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/merge-dmps.jq}
fitted=()
while IFS= read -r shard; do
  [ -n "$shard" ] || continue
  file=$fit_dir/$(basename "${shard%.*}").json
  [ -s "$file" ] || { echo "merge.sbatch: error: $file is missing (did its task fail?)" >&2; exit 1; }
  fitted+=("$file")
done <"$list"
jq -s -f "$merge_jq" "${fitted[@]}" >"$output.tmp" || { rm -f "$output.tmp"; exit 1; }
mv "$output.tmp" "$output"
