#!/usr/bin/env bash
# The latent encoder's goal (docs/latent.md, "The default encoder"): the default `eqbench encoder
# train` (only --data, --out, --units, --seed) on units 1-6 of the default dataset, measured by
# `eqbench encoder evaluate --json` on the held-out units 7-8, for seeds 1, 2 and 3. Writes
# results/encoder-goal/goal.md (the table docs/latent.md shows, through scripts/docs_numbers.py),
# the models, their evaluations (seed-K.json) and each training's CPU and wall time.
# Usage: scripts/encoder_goal.sh [DATASET]   (default: results/data/ddr5-6400, generated if absent)
set -euo pipefail
cd "$(dirname "$0")/.."
EQBENCH="${EQBENCH_BUILD_DIR:-build}/bin/eqbench"
data="${1:-results/data/ddr5-6400}"
out=results/encoder-goal
if [[ ! -f "$data/manifest.toml" ]]; then
  "$EQBENCH" data generate --out "$data" --preset ddr5-6400 --seed 1
fi
mkdir -p "$out"
commit="$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
for seed in 1 2 3; do
  TIMEFORMAT='%R %U %S'
  { time "$EQBENCH" encoder train --data "$data" --out "$out/seed-$seed.model" --units 1-6 --seed "$seed" \
    > "$out/seed-$seed.train.log" 2>&3; } 3>&2 2> "$out/seed-$seed.time"
  "$EQBENCH" encoder evaluate "$out/seed-$seed.model" --data "$data" --units 7-8 --json > "$out/seed-$seed.json"
done
python3 - "$out" "$commit" "$(cut -d' ' -f1 /proc/loadavg)" <<'PY'
import json, sys
out, commit, load = sys.argv[1:4]
rows = ["| seed | accuracy | majority rate | over majority | fidelity ρ pooled | ρ within windows | silhouette | I(Z;Y) ≥ bits | training CPU | training wall | goal met |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
for seed in (1, 2, 3):
    m = json.load(open(f"{out}/seed-{seed}.json"))
    wall, user, sys_ = (float(x) for x in open(f"{out}/seed-{seed}.time").read().split())
    majority = max(m["valid_fraction"], 1 - m["valid_fraction"])
    over = m["accuracy"] - majority
    within = m["fidelity_spearman_within_window"]
    met = over >= 0.10 and within is not None and within >= 0.7 and wall <= 15 * 60
    rows.append(f"| {seed} | {m['accuracy']:.3f} | {majority:.3f} | {over:+.3f} | {m['fidelity_spearman']:.2f} | "
                f"{within:.2f} | {m['silhouette']:.2f} | {m['mi_zy_lower_bits']:.2f} | {user + sys_:.0f} s | {wall:.0f} s | "
                f"{'yes' if met else 'no'} |")
text = (f"Measured by `scripts/encoder_goal.sh` at commit {commit} (load average {load} at the end); held-out "
        f"units 7-8, {json.load(open(out + '/seed-1.json'))['windows']} windows. Goal: accuracy ≥ majority + 0.10, "
        "ρ within windows ≥ 0.7, training ≤ 15 min.\n\n" + "\n".join(rows) + "\n")
open(f"{out}/goal.md", "w").write(text)
print(text)
PY
