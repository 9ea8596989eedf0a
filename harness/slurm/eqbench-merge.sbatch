#!/usr/bin/env bash
# The job after the array (docs/cluster.md): merges the N shard stores DIR/shard-1..N into
# DIR/results.db, prints its status and, when this eqbench has the command, its report.
# submit.sh submits it with --dependency=afterok:<array job> as
#
#   sbatch eqbench-merge.sbatch EQBENCH DIR N
#
# The merged store is rebuilt from the shards each time, so running it again after a resumed
# shard replaces the old one.
#SBATCH --job-name=eqbench-merge
#SBATCH --cpus-per-task=1
set -euo pipefail

if [[ $# -ne 3 ]]; then
  echo "eqbench-merge.sbatch: usage: sbatch eqbench-merge.sbatch EQBENCH DIR N" >&2
  exit 2
fi
eqbench=$1 dir=$2 shards=$3

shard_dirs=()
for ((k = 1; k <= shards; ++k)); do shard_dirs+=("$dir/shard-$k"); done

# eqbench merge refuses an existing store: merge beside it, then swap the new one in. A
# leftover -wal/-shm of the old store must go with it (SQLite would replay it into the new one).
staging="$dir/.merge-${SLURM_JOB_ID:-$$}"
rm -rf "$staging"
"$eqbench" merge "${shard_dirs[@]}" --out "$staging"
rm -f "$dir/results.db-wal" "$dir/results.db-shm"
mv -f "$staging/results.db" "$dir/results.db"
rm -rf "$staging"

"$eqbench" status "$dir"
if "$eqbench" report --help >/dev/null 2>&1; then
  "$eqbench" report "$dir"
else
  echo "eqbench-merge.sbatch: this eqbench has no 'report' command: the report is skipped (run 'eqbench report $dir' with a build that has one)"
fi
