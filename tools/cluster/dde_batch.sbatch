#!/usr/bin/env bash
# One file of a `dde batch` per Slurm array task: task N runs line N of LIST (a plan that
# `dde batch GRAPH --inputs ... --out OUT --plan LIST` wrote), so the results land in OUT as a
# `dde batch` on one machine leaves them: OUT/<stem>/ once a file is done, one line per file in
# OUT/manifest.jsonl (appended under a lock). OUT must be on a filesystem every node shares.
#
#   build/dde batch graphs/video.yaml --inputs /shared/clips --out /shared/out --plan /shared/out/plan.txt
#   sbatch --array=1-$(wc -l < /shared/out/plan.txt) tools/cluster/dde_batch.sbatch \
#          graphs/video.yaml /shared/out/plan.txt /shared/out [--set NODE.PARAM=VALUE ...]
#
# Run from the checkout (the task's working folder is the one sbatch was called in; DDE=path
# names another dde executable). docs/cluster.md: gathering, re-running, sizing.
#SBATCH --job-name=dde-batch
#SBATCH --cpus-per-task=2
#SBATCH --output=dde-batch-%A_%a.out
set -euo pipefail

if [ $# -lt 3 ]; then
  echo "dde_batch.sbatch: usage: sbatch --array=1-N dde_batch.sbatch GRAPH LIST OUT [dde batch options]" >&2
  exit 2
fi
graph=$1 list=$2 out=$3
shift 3
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "dde_batch.sbatch: SLURM_ARRAY_TASK_ID is not set: submit it as a job array (sbatch --array=1-N)" >&2
  exit 2
fi
file=$(sed -n "${SLURM_ARRAY_TASK_ID}p" "$list")
if [ -z "$file" ]; then
  echo "dde_batch.sbatch: $list has no line $SLURM_ARRAY_TASK_ID (it lists $(wc -l < "$list") files)" >&2
  exit 2
fi
exec "${DDE:-build/dde}" batch "$graph" --inputs "$file" --out "$out" -j 1 --quiet "$@"
