#!/usr/bin/env bash
# The paper's Table III (docs/latent.md): trains the five encoders (ib, ae, ae-cls and cae on the
# eye's envelopes, and ib-paper, the paper's raw-sample encoder) on units 1-6, runs PSO against
# each encoder's latent proxy on the held-out units 7-8 (scored by the true eye), then writes
# Table III with each encoder's figures, the proxy's fidelity check, the latent projection figures
# and the paper's values as reference (results/table3-PROFILE/table3.md) and the usual report
# tables; last, the ib encoder sweep over beta and the latent dimension with the information plane
# and the figure against l (results/table3-PROFILE/sweep/sweep.md).
# Usage: scripts/table3.sh [quick|quick-sorted|standard|full]   (quick: Table III about 4 CPU-minutes, under 15 minutes on 2
# cores; the sweep about 6 CPU-minutes more; full: days)
# Running it again resumes: trained encoders and finished trials are reused; trials computed by
# an older build of eqbench or of their plugin are rerun (--rerun-changed, docs/store.md).
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:-quick}"
case "$profile" in quick | quick-sorted | standard | full) ;; *)
  echo "table3.sh: error: unknown profile '$profile' (quick, quick-sorted, standard or full)" >&2
  exit 2
  ;;
esac
bash scripts/build.sh
EQBENCH="${EQBENCH_BUILD_DIR:-build}/bin/eqbench"
out="results/table3-${profile}"
"$EQBENCH" run harness/experiments/table3_encoders.toml --profile "$profile" --out "$out" --jobs "${EQBENCH_JOBS:-2}" --rerun-changed
"$EQBENCH" encoder table "$out"
"$EQBENCH" report "$out" --out "$out/tables"
# The sweep trains its encoders as the profile trains Table III's ([encoder_training] of the TOML).
case "$profile" in
  full) sweep_training=(--train-windows-per-unit 5000 --epochs 200) ;;
  standard) sweep_training=(--train-windows-per-unit 500 --epochs 60) ;;
  quick-sorted) sweep_training=(--train-windows-per-unit 150 --epochs 30 --input sorted) ;;
  *) sweep_training=(--train-windows-per-unit 150 --epochs 30) ;;  # quick
esac
"$EQBENCH" encoder sweep --data "$out/dataset" --out "$out/sweep" "${sweep_training[@]}"
echo "Table III (${profile}): $out/table3.md; report tables: $out/tables/index.md; sweep: $out/sweep/sweep.md"
