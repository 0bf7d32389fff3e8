#!/usr/bin/env bash
# Submits a patwin sweep to Slurm: an array job with one shard per task (sweep.sbatch), then
# the collect step (collect.sbatch) as a job that runs once every task has succeeded.
#
#   deploy/slurm/submit.sh [--wait] [--timeout S] SWEEP.json OUT_DIR [TASKS] [-- SBATCH_ARGS...]
#
# TASKS     array tasks, i.e. shards (default 4).
# --wait    wait for the collect job; exit 0 when it completed, 1 (after showing the failed
#           tasks' logs) when it or a shard failed.
# --timeout with --wait: after S seconds cancel both jobs and exit 124.
# SBATCH_ARGS go to both sbatch calls (e.g. --partition=..., --time=...); sbatch's SBATCH_*
# environment variables work too. PATWIN names the binary (default: patwin on PATH).
# Prints sweep_job=ID and collect_job=ID on stdout. Logs go to OUT_DIR/slurm/. The same command
# again resumes an interrupted or failed sweep: every shard skips the cases it has rows for.
set -euo pipefail

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() { echo "submit: $*" >&2; exit 1; }
usage() {
    echo "usage: $0 [--wait] [--timeout S] SWEEP.json OUT_DIR [TASKS] [-- SBATCH_ARGS...]" >&2
    exit 2
}

wait=0 timeout=0
while (($#)); do
    case $1 in
    --wait) wait=1; shift ;;
    --timeout) [[ ${2:-} =~ ^[0-9]+$ ]] || usage; timeout=$2; shift 2 ;;
    -h | --help) usage ;;
    -*) usage ;;
    *) break ;;
    esac
done
(($# >= 2)) || usage
sweep=$1 out=$2 tasks=4
shift 2
if (($#)) && [[ $1 != -- ]]; then tasks=$1; shift; fi
if (($#)); then [[ $1 == -- ]] || usage; shift; fi
extra=("$@")
[[ $tasks =~ ^[1-9][0-9]*$ ]] || die "TASKS must be a positive integer, not '$tasks'"
[[ -f $sweep ]] || die "no sweep file $sweep"

# The jobs run elsewhere (another cwd, maybe another host): hand them absolute paths.
patwin=${PATWIN:-patwin}
if [[ $patwin == */* ]]; then
    patwin=$(realpath "$patwin")
else
    patwin=$(command -v "$patwin") || die "$patwin is not on PATH (set PATWIN to the binary)"
fi
[[ -x $patwin ]] || die "PATWIN $patwin is not an executable"
sweep=$(realpath "$sweep")
# The same command again resumes: each shard reruns only its cases without a row (patwin
# refuses a shard directory of another sweep). Shards of another count would not be merged.
for d in "$out"/shard-*-of-*; do
    [[ -e $d ]] || continue
    [[ $d == *-of-"$tasks" ]] || die "$out holds shards of another task count ($(basename "$d")); use TASKS=${d##*-of-} to resume them, or another OUT_DIR"
done
mkdir -p "$out/slurm"
out=$(realpath "$out")

# Passed through the environment (--export=ALL) rather than --export=VAR=value, which would
# split values at commas.
export SWEEP=$sweep OUT=$out PATWIN=$patwin

sweep_job=$(sbatch --parsable --export=ALL --array="0-$((tasks - 1))" \
    --output="$out/slurm/sweep-%A_%a.out" "${extra[@]}" "$HERE/sweep.sbatch")
sweep_job=${sweep_job%%;*} # --parsable prints ID or ID;CLUSTER
# --kill-on-invalid-dep: a failed shard cancels the collect job instead of leaving it pending.
if ! collect_job=$(sbatch --parsable --export=ALL --dependency="afterok:$sweep_job" \
    --kill-on-invalid-dep=yes --output="$out/slurm/collect-%j.out" "${extra[@]}" "$HERE/collect.sbatch"); then
    scancel "$sweep_job" || true
    die "could not submit the collect job; cancelled the sweep job $sweep_job"
fi
collect_job=${collect_job%%;*}
echo "sweep_job=$sweep_job"
echo "collect_job=$collect_job"
echo "submit: $tasks shards of $sweep into $out (logs in $out/slurm)" >&2
((wait)) || exit 0

# The state of job $1 (no accounting daemon here: ask slurmctld, which keeps finished jobs
# for MinJobAge seconds).
job_state() {
    local line
    line=$(scontrol -o show job "$1" 2>/dev/null | head -n1) || return 1
    [[ $line =~ JobState=([A-Z_]+) ]] || return 1
    echo "${BASH_REMATCH[1]}"
}

# The array's tasks that did not complete, with the tail of their logs.
report_failures() {
    local line id state code
    scontrol -o show job "$sweep_job" 2>/dev/null | while read -r line; do
        [[ $line =~ ArrayTaskId=([0-9]+) ]] || continue
        id=${BASH_REMATCH[1]} state='?' code=
        [[ $line =~ JobState=([A-Z_]+) ]] && state=${BASH_REMATCH[1]}
        [[ $state == COMPLETED ]] && continue
        [[ $line =~ ExitCode=([0-9:]+) ]] && code=" (exit code ${BASH_REMATCH[1]})"
        echo "submit: shard task $id: $state$code" >&2
        if [[ -f $out/slurm/sweep-${sweep_job}_$id.out ]]; then
            tail -n 15 "$out/slurm/sweep-${sweep_job}_$id.out" | sed 's/^/    /' >&2
        fi
    done
    if [[ -f $out/slurm/collect-$collect_job.out ]]; then
        echo "submit: collect log:" >&2
        tail -n 15 "$out/slurm/collect-$collect_job.out" | sed 's/^/    /' >&2
    fi
}

start=$SECONDS misses=0
while :; do
    if ! state=$(job_state "$collect_job"); then
        # Tolerate a busy slurmctld for a while; a job it purged is an error.
        ((++misses < 30)) || die "slurmctld does not know the collect job $collect_job (any more)"
        sleep 1
        continue
    fi
    misses=0
    case $state in
    COMPLETED)
        echo "submit: done in $((SECONDS - start))s: $out/results.csv" >&2
        exit 0
        ;;
    PENDING | CONFIGURING | RUNNING | COMPLETING | SUSPENDED | REQUEUED | REQUEUE_HOLD | REQUEUE_FED | RESIZING | SIGNALING | STAGE_OUT) ;;
    *)
        echo "submit: the collect job $collect_job ended $state" >&2
        report_failures
        exit 1
        ;;
    esac
    if ((timeout && SECONDS - start >= timeout)); then
        scancel "$sweep_job" "$collect_job" || true
        echo "submit: timed out after ${timeout}s; cancelled jobs $sweep_job and $collect_job" >&2
        exit 124
    fi
    sleep 1
done
