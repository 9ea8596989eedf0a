#!/usr/bin/env bash
# Reruns the quick profile of Table I from scratch and fails when README.md's quick Table I (the
# block `table quick/table1-dfe notime`, written by scripts/docs_numbers.py) differs from it.
# Usage: readme_table1_test.sh EQBENCH SOURCE_DIR
set -euo pipefail
eqbench="$1"
source_dir="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$eqbench" run "$source_dir/harness/experiments/table1_dfe.toml" --profile quick --out "$work/quick/runs/table1_dfe" \
  --jobs "${EQBENCH_JOBS:-2}" > "$work/run.log" 2>&1 || { tail -20 "$work/run.log"; exit 1; }
"$eqbench" report "$work/quick/runs/table1_dfe" --out "$work/quick/tables" --format json --no-plots > /dev/null
python3 "$source_dir/scripts/docs_numbers.py" check --results "$work" --block "table quick/table1-dfe notime" \
  "$source_dir/README.md"
