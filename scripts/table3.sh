#!/usr/bin/env bash
# The paper's Table III (docs/latent.md): trains the four encoders (ib, ae, ae-cls, cae) on units
# 1-6, runs PSO against each encoder's latent proxy on the held-out units 7-8 (scored by the true
# eye), then writes Table III with each encoder's figures, the proxy's fidelity check and the
# paper's values as reference (results/table3-PROFILE/table3.md) and the usual report tables.
# Usage: scripts/table3.sh [quick|full]   (quick: under 15 minutes on 2 cores; full: days)
# Running it again resumes: trained encoders and finished trials are reused.
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:-quick}"
bash scripts/build.sh
EQBENCH=build/bin/eqbench
out="results/table3-${profile}"
"$EQBENCH" run harness/experiments/table3_encoders.toml --profile "$profile" --out "$out" --jobs "${EQBENCH_JOBS:-2}"
"$EQBENCH" encoder table "$out"
"$EQBENCH" report "$out" --out "$out/tables"
echo "Table III (${profile}): $out/table3.md; report tables: $out/tables/index.md"
