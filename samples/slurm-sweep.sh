#!/usr/bin/env bash
# Run a railvti study on a Slurm cluster: a job array with one shard of the
# study per array task, then a merge job that joins the shards' manifests.
#
# Submit from a login node (the output folder must be on a file system the
# compute nodes share):
#
#   bash samples/slurm-sweep.sh samples/studies/paper-modulus-dip.toml runs/modulus-dip 10
#
# which checks the study, then submits
#
#   sbatch --array=0-9 samples/slurm-sweep.sh STUDY OUT        # 10 shards, I = 0..9
#   sbatch --dependency=afterany:<array> --wrap "railvti sweep --merge OUT"
#
# Shard indices are 0-based: an array of N tasks is --array=0-(N-1), and task
# I runs `railvti sweep STUDY --out OUT --shard I/N` (runs k with k mod N = I).
# Every task writes its runs and OUT/manifest-shard-I-of-N.csv; the merge
# writes OUT/manifest.csv, marking runs of shards that never finished
# `missing`. Resubmitting the same command resumes: complete runs are skipped,
# killed or failed ones are redone. At the time limit Slurm sends SIGTERM:
# railvti stops its runs at the current step and writes the manifest first.
#
# Environment: RAILVTI (the railvti binary, default `railvti` on PATH).

#SBATCH --job-name=railvti-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
#SBATCH --output=railvti-sweep-%A_%a.out

set -euo pipefail
RAILVTI=${RAILVTI:-railvti}
usage="usage: bash $0 STUDY OUT_DIR [N_SHARDS]   (submits the array and the merge)"

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
    # Submitting: check the study here, so a bad one fails now (exit 2), not in N jobs.
    study=${1:?$usage}
    out=${2:?$usage}
    n=${3:-10}
    if ! [[ $n =~ ^[1-9][0-9]*$ ]]; then
        echo "N_SHARDS must be a whole number >= 1, got '$n'" >&2
        exit 2
    fi
    mkdir -p "$out"
    set +e
    "$RAILVTI" sweep "$study" --dry-run --shard "0/$n" > "$out/dry-run.txt"
    code=$?
    set -e
    # 0: fine; 1: some combinations are impossible (they will be reported as failed)
    if ((code > 1)); then
        echo "the study does not plan (exit $code): see $out/dry-run.txt" >&2
        exit "$code"
    fi
    array=$(sbatch --parsable --array=0-$((n - 1)) "$0" "$study" "$out")
    merge=$(sbatch --parsable --dependency=afterany:"$array" --job-name=railvti-merge \
        --cpus-per-task=1 --time=00:10:00 --output="$out/merge-%j.out" \
        --wrap "$(printf '%q sweep --merge %q' "$RAILVTI" "$out")")
    echo "submitted array job $array (shards 0-$((n - 1))) and merge job $merge; results in $out"
    exit 0
fi

# One array task: shard I of N, 0-based. With --array=0-(N-1) as above this is
# exactly --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; subtracting the
# first id also makes a hand-written --array=1-N work.
study=${1:?$usage}
out=${2:?$usage}
if [[ ${SLURM_ARRAY_TASK_STEP:-1} != 1 ]]; then
    echo "use a contiguous array (--array=0-(N-1)), not a step of $SLURM_ARRAY_TASK_STEP" >&2
    exit 2
fi
i=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
# exec: Slurm's SIGTERM at the time limit reaches railvti directly.
exec "$RAILVTI" sweep "$study" --out "$out" \
    --shard "$i/$SLURM_ARRAY_TASK_COUNT" -j "${SLURM_CPUS_PER_TASK:-1}"
