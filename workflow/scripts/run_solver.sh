#!/usr/bin/env bash
# Rule solve: run the solver and record how it ended.
#   run_solver.sh SOLVER PRM THREADS LOG STATUS TOLERATE
# A run that fails stops the job with the solver's exit code, unless TOLERATE is "yes"
# (a sweep's point) and the run diverged or inverted the mesh (exit 2 or 3): that is a
# result, kept with what the solver wrote up to its last good step.
set -uo pipefail
solver=$1 prm=$2 threads=$3 log=$4 status=$5 tolerate=$6
"$solver" "$prm" --set "Output/Threads=$threads" > "$log" 2>&1
code=$?
if [ "$code" -eq 0 ]; then
    echo finished > "$status"
elif [ "$tolerate" = yes ] && { [ "$code" -eq 2 ] || [ "$code" -eq 3 ]; }; then
    echo "ended early: solver exit code $code, see $log" > "$status"
else
    exit "$code"
fi
