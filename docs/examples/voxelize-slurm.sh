#!/usr/bin/env bash
# Voxelize a list of meshes on a Slurm cluster as a job array: each array task takes its
# share of the list and converts it with one voxsmith-cli batch.
#   sbatch --array=0-99 docs/examples/voxelize-slurm.sh LIST OUT [voxsmith-cli voxelize options...]
# LIST: a text file, one mesh path per line. OUT: a shared folder for the results.
# Task N of an array of T tasks (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT) converts lines
# N, N + T, N + 2T, ... so tasks get equal shares whatever the array size. Each task writes
# OUT/task-N.log; its exit status is non-zero when a mesh failed (sacct shows which tasks).
# Resubmit the failed tasks alone with: sbatch --array=3,17 ...
#SBATCH --job-name=voxsmith
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=02:00:00
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,10p' "$0" >&2; exit 2; }
list=$1 out=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?run this with sbatch --array (or set SLURM_ARRAY_TASK_ID)}
tasks=${SLURM_ARRAY_TASK_COUNT:-1}
cli=${VOXSMITH_CLI:-voxsmith-cli}
mkdir -p "$out"
mine=()
n=0
while IFS= read -r mesh || [ -n "$mesh" ]; do
    [ -n "$mesh" ] || continue
    if [ $(( n % tasks )) -eq "$task" ]; then mine+=("$mesh"); fi
    n=$(( n + 1 ))
done < "$list"
if [ ${#mine[@]} -eq 0 ]; then
    echo "task $task of $tasks: nothing to do ($n meshes in $list)" | tee "$out/task-$task.log"
    exit 0
fi
# One process for the share: voxsmith-cli's batch goes on past a failed mesh and says which.
"$cli" voxelize "${mine[@]}" -o "$out/" -j "${JOBS:-1}" "$@" 2>&1 | tee "$out/task-$task.log"
exit "${PIPESTATUS[0]}"
