#!/bin/bash
# The grasp database as a Slurm job array: 8 tasks, each builds shard i/8 into its own file
# (the shard comes from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT), then one merge.
#
#   jobid=$(sbatch --parsable agent/deploy/slurm-db-build.sh)
#   sbatch --dependency=afterok:$jobid --wrap 'agent db merge grasps.sqlite grasps-[0-7].sqlite'
#
# Arguments after the script replace the build's inputs (by default the SoftHand, the MVBB
# planner and the built-in objects), e.g.
#   sbatch --array=0-3 agent/deploy/slurm-db-build.sh --hand reflex --planner mvbb --objects ycb
# and options of sbatch on its command line override the #SBATCH lines below.
#
# `agent` must be on PATH with its plugins (lib*.so) next to it or in GRASP_HAND_PATH, and every
# task must run the same command (merge refuses shards of different configurations).
# Builds resume: resubmitting the array (or `scontrol requeue` of a task) reruns only what is
# missing; on a time limit Slurm's SIGTERM lets the trials in flight finish and be stored.
# tests/scripts/slurm-db-build-test runs this script on a single-node cluster.
#SBATCH --job-name=grasp-db
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=grasp-db-%A_%a.log
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?is not set: submit this script as a job array (sbatch --array=0-7 ...)}"
if [[ $# -eq 0 ]]; then
    set -- --hand softhand --planner mvbb --objects builtin
fi
exec agent db build --db "grasps-$SLURM_ARRAY_TASK_ID.sqlite" \
    --jobs "${SLURM_CPUS_PER_TASK:-2}" --progress lines "$@"
