#!/usr/bin/env bash
# Rule solve: run the solver and record how it ended.
#   run_solver.sh SOLVER PRM MESH THREADS LOG STATUS TOLERATE [TIME_LIMIT] [LAUNCHER]
# THREADS are the solver's threads per process. LAUNCHER, one argument, is the command that
# starts the solver on several MPI processes (mpirun -np 2 --oversubscribe, srun -n 2);
# empty or missing: one process, started directly.
#
# How the run ended is read from the solver's exit code (its message is only quoted):
#   0 finished, 1 bad input, 2 Newton did not converge, 3 mesh inverted (det F <= 0),
#   4 another error, 5 non-finite values, 6 stopped by SIGTERM or SIGINT after a step, its
#   checkpoint written; 124 or 137: stopped by timeout at TIME_LIMIT.
# STATUS says how, one line:
#   finished
#   newton failed: <the solver's message>      (exit 2)
#   mesh inverted: <the solver's message>      (exit 3, with where det F <= 0)
#   non-finite: <the solver's message>         (exit 5, a residual or state NaN or infinite)
#   time limit: <TIME_LIMIT> s of wall time    (stopped by timeout)
# A run that fails stops the job with the solver's exit code, unless TOLERATE is "yes" (a
# sweep's point): there a run that diverged, inverted the mesh, went non-finite (exit 2, 3,
# 5) or ran past TIME_LIMIT seconds of wall time (0 or none: no limit) is a result, kept
# with what the solver wrote up to its last good step.
#
# A failed job loses its declared outputs (Snakemake deletes them), so before it stops, what
# explains the failure is copied to the case's failed/ folder (beside solver/, not an
# output): the table up to the last good step, used_parameters.prm, the log, the last good
# state (last_good.*) and a status.txt as above (also bad input, interrupted, error) with the
# exit code; stderr names the folder. A run that ends well removes a failed/ left by an
# earlier one.
#
# A run stopped by SIGTERM or SIGINT (SLURM's --signal ahead of a job's time limit, see
# profiles/slurm; Ctrl-C) exits 6 with its checkpoint written: the job fails, and the
# next run of the workflow goes on from the checkpoint (resume_flag.sh). The signal reaches
# the solver itself (SLURM signals every process of the job step, a terminal its foreground
# process group); this script only waits for it. A run that was killed outright goes on
# from its last periodic checkpoint. Either only with the very solver, parameter file and
# mesh the checkpoint was written with; anything else starts at t = 0.
set -uo pipefail
solver=$1 prm=$2 mesh=$3 threads=$4 log=$5 status=$6 tolerate=$7 limit=${8:-0}
launcher=()
if [ -n "${9:-}" ]; then
    read -ra launcher <<< "$9"
    if [ "$(id -u)" = 0 ]; then
        # Open MPI's mpirun refuses to start processes as root (a container's only user)
        # unless both of these say it may; other launchers ignore them
        export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    fi
fi
out_dir=$(dirname "$status")
failed=$(dirname "$out_dir")/failed
mkdir -p "$out_dir"
restart=$(bash "$(dirname "$0")/resume_flag.sh" "$out_dir" --restart "$solver" "$prm" "$mesh") || exit 1
limiter=()
if [ "$limit" != 0 ]; then
    # SIGTERM first (the solver finishes its step and stops), SIGKILL 10 s later for a
    # solver that does not stop
    limiter=(timeout --kill-after=10 "$limit")
fi
# A SIGTERM or SIGINT for this script is the solver's too: wait for it to stop (bash runs
# the trap once the solver has exited) instead of dying and leaving it behind.
trap 'echo "run_solver.sh: a stop was asked for; waiting for the solver" >&2' TERM INT
# shellcheck disable=SC2086  # $restart is empty or one word
"${limiter[@]}" "${launcher[@]}" "$solver" "$prm" $restart --set "Output/Threads=$threads" > "$log" 2>&1
code=$?
# The solver's own words on why it stopped: its first "Error:" line, without the residual
# history (which the log keeps) but with what the step cuts came to.
error=$(grep -m1 '^Error: ' "$log" | cut -c8-)
error=${error#mesh inversion: }
message=$(printf '%s' "${error%%. Residual history:*}" | cut -c1-300)
cuts=$(printf '%s' "$error" | grep -o '\[after [^]]*\]')
[ -n "$cuts" ] && message="$message $cuts"

table="$out_dir/statistics.txt"
complete_rows() {
    # The table of a run stopped from outside is statistics.txt.tmp: its complete rows (as
    # many fields as the header) are the run up to its last step.
    awk 'NR == 1 { n = NF } NF == n' "$table.tmp"
}

kind=""
case "$code" in
    0) kind="finished" ;;
    1) kind="bad input" ;;
    2) kind="newton failed" ;;
    3) kind="mesh inverted" ;;
    5) kind="non-finite" ;;
    6) kind="interrupted" ;;
    124 | 137) [ "$limit" != 0 ] && kind="time limit" ;;
esac
[ -n "$kind" ] || kind="error"
if [ "$kind" = "time limit" ]; then
    message="$limit s of wall time"
elif [ -z "$message" ]; then
    message="no message; exit $code"
fi

# In a sweep, these outcomes are results
result=no
case "$kind" in "newton failed" | "mesh inverted" | non-finite | "time limit") result=$tolerate ;; esac
if [ "$code" -eq 0 ]; then
    echo finished > "$status"
elif [ "$result" = yes ] && [ "$kind" != "time limit" ]; then
    echo "$kind: $message (see $log)" > "$status"
elif [ "$result" = yes ]; then
    if [ -f "$table.tmp" ]; then
        complete_rows > "$table" && rm -f "$table.tmp"
    fi
    echo "time limit: $message (see $log)" > "$status"
else
    # The job fails: keep what explains it where Snakemake does not delete it.
    note=""
    if [ "$kind" = interrupted ] && [ -f "$out_dir/checkpoint.bin" ]; then
        note="interrupted (exit 6): its checkpoint is $out_dir/checkpoint.bin; run the workflow again to resume"
    elif [ "$kind" = interrupted ]; then
        note="interrupted (exit 6), without a checkpoint: the next run starts at t = 0"
    fi
    [ -n "$note" ] && echo "$note" >> "$log"
    rm -rf "$failed"
    mkdir -p "$failed"
    if [ -f "$table" ]; then
        cp "$table" "$failed/statistics.txt"
    elif [ -f "$table.tmp" ]; then
        complete_rows > "$failed/statistics.txt"
    fi
    for file in "$out_dir/used_parameters.prm" "$out_dir"/last_good.*; do
        [ -f "$file" ] && cp "$file" "$failed/"
    done
    cp "$log" "$failed/$(basename "$log")"
    echo "$kind: $message (exit $code; see $failed/$(basename "$log"))" > "$failed/status.txt"
    [ -n "$note" ] && echo "$note" >&2
    echo "solve failed (exit $code, $kind): kept its table, status, log and last good state in $failed/" >&2
    exit "$code"
fi
# The job ends well: a failed/ of an earlier run would tell of a run that is gone.
rm -rf "$failed"
