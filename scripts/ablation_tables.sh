#!/usr/bin/env bash
# The paper's ablation Tables IV-VIII (docs/experiments.md, "Tables IV-VIII"): runs each table's
# experiment file with one profile and writes its report into results/<table>-PROFILE/tables.
# Usage: scripts/ablation_tables.sh [quick|full] [table4_distributional ...]   (default: all five)
# quick: about 5-10 minutes per table on 2 cores (measured: docs/experiments.md); full: days.
# Running it again resumes: trained encoders and finished trials are reused; trials computed by
# an older build of eqbench or of their plugin are rerun (--rerun-changed, docs/store.md).
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:-quick}"
shift || true
tables=("$@")
[ ${#tables[@]} -gt 0 ] || tables=(table4_distributional table5_risk table6_distance table7_generalization table8_robustness)
bash scripts/build.sh
EQBENCH="${EQBENCH_BUILD_DIR:-build}/bin/eqbench"
for table in "${tables[@]}"; do
  out="results/${table}-${profile}"
  "$EQBENCH" run "harness/experiments/${table}.toml" --profile "$profile" --out "$out" --jobs "${EQBENCH_JOBS:-2}" --rerun-changed
  "$EQBENCH" report "$out" --out "$out/tables"
  echo "${table} (${profile}): $out/tables/${table}.md"
done
