#!/usr/bin/env bash
# One pathview render as a Slurm job array: task K of M renders shard K/M of
# the samples into OUTDIR/part-K.exr, then one job that waits for them all
# (afterok) merges the parts into OUTDIR/final.exr and final.png.
#
#   app/cluster/slurm-render.sh submit OUTDIR SCENE.obj --spp 4096 [render options]
#       on the login node: submits the array (16 tasks unless SHARDS=M is
#       set) and the dependent merge job, and prints both job ids.
#   sbatch --array=0-15 app/cluster/slurm-render.sh task OUTDIR SCENE.obj --spp 4096 ...
#   sbatch --dependency=afterok:JOBID --wrap "app/cluster/slurm-render.sh merge OUTDIR"
#       the two halves by hand (JOBID: the array's, from sbatch --parsable).
#
# Every task gets the same options, seed included: the shards then hold
# exactly the samples of one `--spp N` render. PATHVIEW names the executable
# (default: pathview on PATH). OUTDIR must be on a file system every node sees.
# Leave --threads out of the options: each task takes SLURM_CPUS_PER_TASK.
#SBATCH --job-name=pathview
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --output=pathview-%A_%a.log
set -euo pipefail

pathview=${PATHVIEW:-pathview}
mode=${1:?usage: slurm-render.sh submit|task|merge OUTDIR [SCENE.obj render options]}
outdir=${2:?usage: slurm-render.sh $mode OUTDIR ...}
shift 2

case "$mode" in
  submit)
    shards=${SHARDS:-16}
    mkdir -p "$outdir"
    array=$(sbatch --parsable --array=0-$((shards - 1)) "$0" task "$outdir" "$@")
    array=${array%%;*}
    # --wrap, not this script: its #SBATCH --array line would make the merge an array too.
    merge=$(sbatch --parsable --dependency=afterok:"$array" --job-name=pathview-merge \
      --output="$outdir/merge.log" --wrap "$(printf '%q ' bash "$0" merge "$outdir")")
    echo "submitted shards: job $array (array 0-$((shards - 1))), merge: job ${merge%%;*}"
    ;;
  task)
    : "${SLURM_ARRAY_TASK_ID:?task mode runs as a Slurm array task (SLURM_ARRAY_TASK_ID unset)}"
    # Slurm sets the array's size; --array=0-15 gives 16.
    shards=${SLURM_ARRAY_TASK_COUNT:-16}
    threads=${SLURM_CPUS_PER_TASK:-0}
    mkdir -p "$outdir"
    exec "$pathview" render "$@" --threads "$threads" --shard "$SLURM_ARRAY_TASK_ID/$shards" \
      --out "$outdir/part-$SLURM_ARRAY_TASK_ID.exr"
    ;;
  merge)
    # The merge names a missing or foreign part and exits 2.
    exec "$pathview" merge "$outdir"/part-*.exr --out "$outdir/final.exr" --out "$outdir/final.png" "$@"
    ;;
  *)
    echo "slurm-render.sh: unknown mode '$mode' (submit, task or merge)" >&2
    exit 2
    ;;
esac
