#!/usr/bin/env bash
# Rule solve: run the solver and record how it ended.
#   run_solver.sh SOLVER PRM MESH THREADS LOG STATUS TOLERATE
# A run that fails stops the job with the solver's exit code, unless TOLERATE is "yes"
# (a sweep's point) and the run diverged or inverted the mesh (exit 2 or 3): that is a
# result, kept with what the solver wrote up to its last good step.
#
# A run that was interrupted (a cluster's time limit, a killed job) goes on from its last
# checkpoint when it is run again with the very solver, parameter file and mesh the
# checkpoint was written with; anything else starts at t = 0.
set -uo pipefail
solver=$1 prm=$2 mesh=$3 threads=$4 log=$5 status=$6 tolerate=$7
out_dir=$(dirname "$status")
mkdir -p "$out_dir"
restart=$(bash "$(dirname "$0")/resume_flag.sh" "$out_dir" --restart "$solver" "$prm" "$mesh") || exit 1
# shellcheck disable=SC2086  # $restart is empty or one word
"$solver" "$prm" $restart --set "Output/Threads=$threads" > "$log" 2>&1
code=$?
if [ "$code" -eq 0 ]; then
    echo finished > "$status"
elif [ "$tolerate" = yes ] && { [ "$code" -eq 2 ] || [ "$code" -eq 3 ]; }; then
    echo "ended early: solver exit code $code, see $log" > "$status"
else
    exit "$code"
fi
