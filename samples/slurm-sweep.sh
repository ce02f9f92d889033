#!/usr/bin/env bash
# Run a railvti study on a Slurm cluster: a job array with one shard of the
# study per array task, then a merge job that joins the shards' manifests.
#
# Submit from a login node (the output folder must be on a file system the
# compute nodes share):
#
#   bash samples/slurm-sweep.sh STUDY OUT_DIR [N_SHARDS] [-- SBATCH_OPTION...]
#   bash samples/slurm-sweep.sh samples/studies/paper-modulus-dip.toml runs/modulus-dip 10
#   RAILVTI_CPUS_PER_TASK=2 RAILVTI_TIME=30:00 bash samples/slurm-sweep.sh study.toml runs 3
#   bash samples/slurm-sweep.sh study.toml runs 8 -- --partition=short --account=proj --mem-per-cpu=1G
#
# which checks the study and the request, then submits
#
#   sbatch --array=0-9 --cpus-per-task=C --time=T [--partition=P] [OPTIONS] samples/slurm-sweep.sh STUDY OUT
#   sbatch --dependency=afterany:<array> --cpus-per-task=1 --time=M [--partition=P] [OPTIONS] \
#          --wrap "railvti sweep --merge OUT"
#
# Settings (environment variables; an option after `--` wins over them):
#
#   RAILVTI                the railvti binary (default: `railvti` on PATH)
#   RAILVTI_CPUS_PER_TASK  CPUs per array task, = railvti's -j (default 4; -c/--cpus-per-task)
#   RAILVTI_TIME           time limit per array task (default 02:00:00; -t/--time), in
#                          Slurm's forms: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS
#   RAILVTI_PARTITION      partition (default: $SBATCH_PARTITION, else the cluster's
#                          default partition; -p/--partition)
#   RAILVTI_MERGE_TIME     time limit of the merge job (default 00:10:00)
#   RAILVTI_BATCH          railvti's --batch in each task: auto (default), off or N
#   RAILVTI_SBATCH_OPTIONS more sbatch options for both jobs, split at spaces
#                          (e.g. "--account=proj --qos=normal"); options after `--`
#                          on the command line go to both jobs too, spaces kept
#   RAILVTI_NO_CHECK=1     submit without the sinfo check below
#
# The check: before submitting, `sinfo` must show the partition, a node in it
# with at least the CPUs asked per task, and a partition time limit at least
# the time asked for (array and merge). A request that does not fit would pend
# forever (reason PartitionConfig or PartitionTimeLimit), so it stops here
# with a message and exit 2, and nothing is submitted. The defaults (4 CPUs,
# 2 hours, 10 minutes for the merge) are lowered to what the partition has,
# with a note; a value you set is never changed.
#
# Shard indices are 0-based: an array of N tasks is --array=0-(N-1), and task
# I runs `railvti sweep STUDY --out OUT --shard I/N -j $SLURM_CPUS_PER_TASK`
# (runs k with k mod N = I). Every task writes its runs and
# OUT/manifest-shard-I-of-N.csv, its output to OUT/railvti-sweep-<array>_<I>.out;
# the merge writes OUT/manifest.csv (output OUT/merge-<job>.out), marking runs
# of shards that never finished `missing`. Resubmitting the same command
# resumes: complete runs are skipped, killed or failed ones are redone. At the
# time limit Slurm sends SIGTERM: railvti stops its runs at the current step
# and writes the manifest first.
#
# No #SBATCH lines for CPUs, time or partition: the submission passes them on
# the sbatch command line, where they can be set as above.

#SBATCH --job-name=railvti-sweep
#SBATCH --output=railvti-sweep-%A_%a.out

set -euo pipefail # ${a[@]+"${a[@]}"}: an empty array under set -u in bash < 4.4 too
RAILVTI=${RAILVTI:-railvti}
usage="usage: bash $0 STUDY OUT_DIR [N_SHARDS] [-- SBATCH_OPTION...]   (submits the array and the merge)"

fail() {
    echo "slurm-sweep.sh: $*" >&2
    exit 2
}

# Seconds of a Slurm time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS);
# -1 for `infinite`/`UNLIMITED`. Fails on anything else.
seconds() {
    local t=$1 d=0 h=0 m=0 s=0
    case ${t,,} in
    infinite | unlimited) echo -1; return 0 ;;
    esac
    if [[ $t =~ ^([0-9]+)-([0-9]+)(:([0-9]+))?(:([0-9]+))?$ ]]; then
        d=${BASH_REMATCH[1]} h=${BASH_REMATCH[2]} m=${BASH_REMATCH[4]:-0} s=${BASH_REMATCH[6]:-0}
    elif [[ $t =~ ^([0-9]+):([0-9]+):([0-9]+)$ ]]; then
        h=${BASH_REMATCH[1]} m=${BASH_REMATCH[2]} s=${BASH_REMATCH[3]}
    elif [[ $t =~ ^([0-9]+):([0-9]+)$ ]]; then
        m=${BASH_REMATCH[1]} s=${BASH_REMATCH[2]}
    elif [[ $t =~ ^([0-9]+)$ ]]; then
        m=${BASH_REMATCH[1]}
    else
        return 1
    fi
    echo $(((((10#$d * 24) + 10#$h) * 60 + 10#$m) * 60 + 10#$s))
}

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
    # Submitting. Positional arguments, then `--` and sbatch options.
    pos=()
    while (($#)) && [[ $1 != -- ]]; do
        pos+=("$1")
        shift
    done
    (($#)) && shift # the `--`
    ((${#pos[@]} >= 2 && ${#pos[@]} <= 3)) || fail "$usage"
    study=${pos[0]}
    out=${pos[1]}
    n=${pos[2]:-10}
    [[ $n =~ ^[1-9][0-9]*$ ]] || fail "N_SHARDS must be a whole number >= 1, got '$n'"

    cpus=${RAILVTI_CPUS_PER_TASK:-}
    time_limit=${RAILVTI_TIME:-${SBATCH_TIMELIMIT:-}}
    partition=${RAILVTI_PARTITION:-${SBATCH_PARTITION:-}}
    merge_time=${RAILVTI_MERGE_TIME:-}
    # The options: RAILVTI_SBATCH_OPTIONS, then those after `--`. CPUs, time and
    # partition are taken out (to be checked and passed once); --array,
    # --dependency and --wrap are the script's own.
    read -r -a env_options <<< "${RAILVTI_SBATCH_OPTIONS:-}"
    all=(${env_options[@]+"${env_options[@]}"} "$@")
    extra=()
    i=0
    while ((i < ${#all[@]})); do
        o=${all[i]}
        next=${all[i + 1]:-}
        case $o in
        --cpus-per-task=*) cpus=${o#*=} ;;
        --time=*) time_limit=${o#*=} ;;
        --partition=*) partition=${o#*=} ;;
        -c | --cpus-per-task) cpus=$next; i=$((i + 1)) ;;
        -t | --time) time_limit=$next; i=$((i + 1)) ;;
        -p | --partition) partition=$next; i=$((i + 1)) ;;
        -c?*) cpus=${o#-c} ;;
        -t?*) time_limit=${o#-t} ;;
        -p?*) partition=${o#-p} ;;
        -a | -a?* | --array | --array=* | -d | -d?* | --dependency | --dependency=* | --wrap | --wrap=*)
            fail "$o: the script sets the array, the dependency and the merge command itself" ;;
        *) extra+=("$o") ;;
        esac
        i=$((i + 1))
    done
    if [[ -n $cpus ]]; then
        [[ $cpus =~ ^[1-9][0-9]*$ ]] || fail "CPUs per task must be a whole number >= 1, got '$cpus'"
    fi
    for t in "$time_limit" "$merge_time"; do
        [[ -z $t ]] || seconds "$t" > /dev/null ||
            fail "time limit '$t' is not a Slurm time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS)"
    done

    command -v sbatch > /dev/null || fail "sbatch not found: run this on a Slurm login node"
    if [[ ${RAILVTI_NO_CHECK:-0} != 1 ]]; then
        command -v sinfo > /dev/null ||
            fail "sinfo not found, so the request cannot be checked (RAILVTI_NO_CHECK=1 submits unchecked)"
        if [[ -z $partition ]]; then
            partition=$(sinfo -h -o '%P' | sed -n 's/\*$//p' | head -n 1) ||
                fail "sinfo failed (is slurmctld reachable?)"
            [[ -n $partition ]] ||
                fail "the cluster has no default partition (sinfo -o %P marks none with *): set RAILVTI_PARTITION"
            default_partition=" (the default partition)"
        fi
        node_cpus=$(sinfo -h -N -p "$partition" -o '%c' | sort -n | tail -n 1) ||
            fail "sinfo -p $partition failed (is slurmctld reachable?)"
        [[ -n $node_cpus ]] ||
            fail "partition '$partition' not found or has no nodes; sinfo lists: $(sinfo -h -o '%P' | tr '\n' ' ')"
        part_time=$(sinfo -h -p "$partition" -o '%l' | head -n 1)
        part_s=$(seconds "$part_time") || part_s=-1 # a limit sinfo prints oddly is not checked
        state=$(sinfo -h -p "$partition" -o '%a' | head -n 1)
        [[ $state == up ]] ||
            echo "note: partition '$partition' is $state: the jobs will wait until it is up" >&2
        echo "partition '$partition'${default_partition:-}: nodes of up to $node_cpus CPUs, time limit $part_time"

        if [[ -z $cpus ]]; then
            cpus=$((node_cpus < 4 ? node_cpus : 4))
            ((cpus == 4)) ||
                echo "note: $cpus CPUs per task, not the default 4: the largest node of '$partition' has $node_cpus" >&2
        elif ((cpus > node_cpus)); then
            fail "$cpus CPUs per task do not fit partition '$partition', whose largest node has $node_cpus CPUs" \
                "(the array would pend forever, reason PartitionConfig): set RAILVTI_CPUS_PER_TASK=$node_cpus or less"
        fi
        # fit NAME VALUE DEFAULT: prints the time to ask for
        fit() {
            local what=$1 value=$2 default=$3 s
            if [[ -z $value ]]; then
                s=$(seconds "$default")
                if ((part_s >= 0 && s > part_s)); then
                    echo "note: $what $part_time, not the default $default: the limit of '$partition'" >&2
                    echo "$part_time"
                else
                    echo "$default"
                fi
                return 0
            fi
            s=$(seconds "$value")
            if ((part_s >= 0 && (s < 0 || s > part_s))); then
                fail "$what $value exceeds the time limit $part_time of partition '$partition'" \
                    "(the job would pend forever, reason PartitionTimeLimit)"
            fi
            echo "$value"
        }
        time_limit=$(fit "time limit" "$time_limit" 02:00:00)
        merge_time=$(fit "merge time limit" "$merge_time" 00:10:00)
    fi
    cpus=${cpus:-4}
    time_limit=${time_limit:-02:00:00}
    merge_time=${merge_time:-00:10:00}
    common=()
    [[ -z $partition ]] || common+=("--partition=$partition")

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
    array=$(sbatch --parsable --array=0-$((n - 1)) --job-name=railvti-sweep \
        --output="$out/railvti-sweep-%A_%a.out" --cpus-per-task="$cpus" --time="$time_limit" \
        ${common[@]+"${common[@]}"} ${extra[@]+"${extra[@]}"} "$0" "$study" "$out")
    array=${array%%;*} # `id;cluster` on a multi-cluster setup
    merge=$(sbatch --parsable --dependency=afterany:"$array" --job-name=railvti-merge \
        --output="$out/merge-%j.out" --cpus-per-task=1 --time="$merge_time" \
        ${common[@]+"${common[@]}"} ${extra[@]+"${extra[@]}"} \
        --wrap "$(printf '%q sweep --merge %q' "$RAILVTI" "$out")")
    merge=${merge%%;*}
    echo "submitted array job $array (shards 0-$((n - 1)); each $cpus CPU(s), $time_limit) and merge job $merge; results in $out"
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
    --shard "$i/$SLURM_ARRAY_TASK_COUNT" -j "${SLURM_CPUS_PER_TASK:-1}" \
    --batch "${RAILVTI_BATCH:-auto}"
