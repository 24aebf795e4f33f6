#!/usr/bin/env bash
# A Slurm job array that runs one piece of a long surf4 job per array task: the frames of an
# animation (--frame-range) or the cells of a profile (--cells). In the command, {range} becomes
# this task's A:B and {i} its piece number (0-based); the pieces split N as scripts/pieces does.
#   sbatch --array=0-9 scripts/surf4-array.sbatch 120 surf4 animate --preset a \
#       --path "0,0,0,0,0,0; 0,90,90,90,90,0; 0,0,0,0,0,0" --frames 120 --frame-range {range} -o frames/a_%04d.png
#   sbatch --array=0-3 scripts/surf4-array.sbatch 20 surf4 profile --preset a --cells {range} -o a-{i}.csv
#   # when all tasks are done:  surf4 profile --merge a-*.csv -o a.csv --plot a.png
#SBATCH --job-name=surf4-pieces
#SBATCH --cpus-per-task=2
#SBATCH --output=surf4-%A_%a.log
set -euo pipefail
if [[ $# -lt 2 || -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "usage: sbatch --array=0-<K-1> $0 N COMMAND... (with {range} and {i} in COMMAND)" >&2
  exit 2
fi
n=$1
shift
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# Slurm copies a batch script away before running it: look for pieces beside the submitted one.
pieces=${SLURM_SUBMIT_DIR:-.}/scripts/pieces
[[ -x $pieces ]] || pieces=$here/pieces
i=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0} ))
k=${SLURM_ARRAY_TASK_COUNT:-1}
range=$("$pieces" "$n" "$k" "$i")
[[ -n $range ]] || exit 0  # more tasks than items: nothing left for this one
args=()
for a in "$@"; do
  a=${a//\{range\}/$range}
  args+=("${a//\{i\}/$i}")
done
exec "${args[@]}"
