#!/bin/bash
# A Monte Carlo study on a SLURM cluster: one shard per array task, then a merge.
#
# Submit from the repository root with the hopsim binary built (cargo build --release):
#   STUDY=scenes/studies/landing_flat.ron SHARDS=16 OUT=out/landing_flat \
#     scripts/slurm/montecarlo.sbatch submit
# Each task runs `hopsim montecarlo STUDY --shard K/SHARDS --out OUT.shards/shard-K --resume`
# (a requeued or restarted task keeps what it had journalled); the merge job waits for all
# tasks (afterok) and writes OUT/ with the same bytes as an unsharded run. The shards are
# beside OUT, not inside it: OUT holds one whole run and nothing else.
#SBATCH --job-name=hopsim-mc
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --requeue
set -euo pipefail

HOPSIM=${HOPSIM:-target/release/hopsim}
: "${STUDY:?set STUDY to the study file}"
: "${SHARDS:?set SHARDS to the number of shards}"
: "${OUT:?set OUT to the output folder}"

case "${1:-}" in
submit)
    array=$(sbatch --parsable --array=1-"$SHARDS" --export=ALL,STUDY,SHARDS,OUT "$0" shard)
    sbatch --dependency=afterok:"$array" --job-name=hopsim-mc-merge --cpus-per-task=1 \
        --export=ALL,STUDY,SHARDS,OUT "$0" merge
    ;;
shard)
    k=${SLURM_ARRAY_TASK_ID:?run as an array task}
    "$HOPSIM" montecarlo "$STUDY" --shard "$k/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
        --resume --out "$OUT.shards/shard-$k"
    ;;
merge)
    dirs=()
    for k in $(seq 1 "$SHARDS"); do dirs+=("$OUT.shards/shard-$k"); done
    "$HOPSIM" merge --out "$OUT" "${dirs[@]}"
    ;;
*)
    echo "usage: STUDY=... SHARDS=N OUT=DIR $0 submit" >&2
    exit 2
    ;;
esac
