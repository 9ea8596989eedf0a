#!/usr/bin/env bash
# The main job: build, generate the default DDR5-6400 dataset, summarize it, write the eye
# report (JSON + PNG) of one raw and one equalized window, run the smoke experiment (every
# search plugin on a small generated dataset), then the quick profile of the paper's Tables I and
# II with every method whose plugin is installed, and write their tables and figures to
# results/quick/tables/. A second main job resumes every run where it stopped, and reruns the
# trials an older build of eqbench or of their plugin computed (--rerun-changed, docs/store.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
EQBENCH=build/bin/eqbench
DATA=results/data/ddr5-6400
if [[ ! -f "$DATA/manifest.toml" ]]; then
  "$EQBENCH" data generate --out "$DATA" --preset ddr5-6400 --seed 1
fi
"$EQBENCH" data info "$DATA" | tee results/data/ddr5-6400-info.txt
"$EQBENCH" eye-report "$DATA" --unit 7 --offset 0 --eq dfe4 --levels 5 --out results/eye-report
"$EQBENCH" run harness/experiments/smoke.toml --out results/smoke --jobs "${EQBENCH_JOBS:-2}" --rerun-changed
"$EQBENCH" status results/smoke
# Tables I and II, quick profile: rows whose plugin is not installed are listed and skipped. One
# folder per table (results/quick/runs/TABLE, with its timing.json); the store is keyed by cell,
# so an edited file reuses every unchanged cell and runs only the new ones (docs/store.md,
# "Growing experiments"). run_tables.sh reports every quick run folder into results/quick/tables.
for table in table1_dfe table2_ctle_dfe; do
  "$EQBENCH" run "harness/experiments/${table}.toml" --profile quick --out "results/quick/runs/${table}" --dry-run \
    | grep '^missing plugin' || true
done
bash scripts/run_tables.sh quick table1_dfe table2_ctle_dfe
echo "main job done: see results/quick/tables/index.md (Tables I and II, quick profile), results/eye-report/ and results/smoke/results.db"
