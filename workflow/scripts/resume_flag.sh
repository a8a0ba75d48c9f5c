#!/usr/bin/env bash
# Whether a job may go on from the checkpoint in its folder.
#   resume_flag.sh DIR FLAG [--also TEXT] FILE...
# Prints FLAG when DIR/checkpoint.bin was written by a run of the very FILES (the program,
# its parameter file, its mesh) and TEXT (settings the job passes on the command line), as
# DIR/checkpoint.stamp records them (the files by their SHA-256 sums); then
# stamps DIR with the FILES of the run about to start. A checkpoint of other files is
# removed, so that it cannot be taken for the new run's if that is interrupted before it
# writes its own. A checkpoint's own fingerprint covers the parameters only: this is what
# keeps a rebuilt program or a new mesh from going on from an old state.
set -euo pipefail
dir=$1 flag=$2
shift 2
also=""
if [ "${1:-}" = --also ]; then
    also=$2
    shift 2
fi
mkdir -p "$dir"
identity="$(sha256sum "$@" | cut -d' ' -f1 | tr '\n' ' ')$also"
if [ -f "$dir/checkpoint.bin" ] && [ "$(cat "$dir/checkpoint.stamp" 2>/dev/null)" = "$identity" ]; then
    echo "$flag"
else
    rm -f "$dir/checkpoint.bin"
fi
echo "$identity" > "$dir/checkpoint.stamp"
