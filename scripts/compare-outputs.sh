#!/usr/bin/env bash
# Snapshots the outputs of BASE_REV (default: origin/main or HEAD~) and of this work tree with
# scripts/snapshot-outputs.sh and diffs them: exit 0 when every file is byte-identical.
#
#   scripts/compare-outputs.sh [BASE_REV] [BASE_SNAPSHOT_DIR]
# A BASE_SNAPSHOT_DIR that already holds a snapshot of BASE_REV is reused.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
base_rev=${1:-HEAD~}
base_out=${2:-$top/target/snapshots/base}
new_out=$top/target/snapshots/new
if [ ! -f "$base_out/demo-result-full.json" ]; then
    wt=$(mktemp -d)
    git -C "$top" worktree add --quiet --detach "$wt" "$base_rev"
    # This tree's list of outputs, run in the base's tree: the script finds its tree as the
    # parent of its own folder, so it goes where the base's own copy is.
    cp "$top/scripts/snapshot-outputs.sh" "$wt/scripts/snapshot-outputs.sh"
    CARGO_TARGET_DIR="$top/target/base-build" bash "$wt/scripts/snapshot-outputs.sh" "$base_out"
    git -C "$top" worktree remove --force "$wt"
fi
bash "$top/scripts/snapshot-outputs.sh" "$new_out"
if diff -r "$base_out" "$new_out" >"$top/target/snapshots/diff.txt"; then
    echo "outputs unchanged: $(ls "$new_out" | wc -l) files byte-identical to $base_rev"
else
    echo "outputs differ from $base_rev (target/snapshots/diff.txt):"
    diff -rq "$base_out" "$new_out" || true
    exit 1
fi
