#!/usr/bin/env bash
# Rule solve: run the solver and record how it ended.
#   run_solver.sh SOLVER PRM MESH THREADS LOG STATUS TOLERATE [TIME_LIMIT] [LAUNCHER]
# THREADS are the solver's threads per process. LAUNCHER, one argument, is the command that
# starts the solver on several MPI processes (mpirun -np 2 --oversubscribe, srun -n 2);
# empty or missing: one process, started directly.
# A run that fails stops the job with the solver's exit code, unless TOLERATE is "yes"
# (a sweep's point): there a run that diverged, inverted the mesh (exit 2 or 3) or ran past
# TIME_LIMIT seconds of wall time (0 or none: no limit) is a result, kept with what the
# solver wrote up to its last good step. STATUS then says how the run ended, one line:
#   finished
#   newton failed: <the solver's message>      (exit 2)
#   non-finite: <the solver's message>         (exit 2, a residual that is NaN or infinite)
#   mesh inverted: <the solver's message>      (exit 3, with where det F <= 0)
#   time limit: <TIME_LIMIT> s of wall time    (stopped by timeout)
#
# A run that was interrupted (a cluster's time limit, a killed job) goes on from its last
# checkpoint when it is run again with the very solver, parameter file and mesh the
# checkpoint was written with; anything else starts at t = 0.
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
mkdir -p "$out_dir"
restart=$(bash "$(dirname "$0")/resume_flag.sh" "$out_dir" --restart "$solver" "$prm" "$mesh") || exit 1
limiter=()
if [ "$limit" != 0 ]; then
    # SIGTERM first, SIGKILL 10 s later for a solver that does not stop
    limiter=(timeout --kill-after=10 "$limit")
fi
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
if [ "$code" -eq 0 ]; then
    echo finished > "$status"
elif [ "$tolerate" = yes ] && [ "$code" -eq 2 ]; then
    case "$message" in
        *"is not finite"*|*"non-finite values"*) kind="non-finite" ;;
        *) kind="newton failed" ;;
    esac
    echo "$kind: $message (see $log)" > "$status"
elif [ "$tolerate" = yes ] && [ "$code" -eq 3 ]; then
    echo "mesh inverted: $message (see $log)" > "$status"
elif [ "$tolerate" = yes ] && [ "$limit" != 0 ] && { [ "$code" -eq 124 ] || [ "$code" -eq 137 ]; }; then
    # Stopped from outside, the solver left its table as statistics.txt.tmp: its complete
    # rows (as many fields as the header) are the run up to its last step.
    table="$out_dir/statistics.txt"
    if [ -f "$table.tmp" ]; then
        awk 'NR == 1 { n = NF } NF == n' "$table.tmp" > "$table" && rm -f "$table.tmp"
    fi
    echo "time limit: $limit s of wall time (see $log)" > "$status"
else
    exit "$code"
fi
