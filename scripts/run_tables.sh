#!/usr/bin/env bash
# Runs the paper's tables at one profile and times them, for the docs' numbers:
#   results/PROFILE/runs/TABLE/     the run folder (eqbench run ... --profile PROFILE; resumes)
#   results/PROFILE/runs/TABLE/timing.json   wall and CPU time of this invocation (eqbench and its
#                                   workers), the machine, the load, the commit, whether it resumed
#   results/PROFILE/runs/TABLE/data-info.txt  `eqbench data info` of the run's dataset
#   results/PROFILE/tables/         eqbench report of every run folder of the profile
# Then `python3 scripts/docs_numbers.py write` writes README.md's and docs/reproduce.md's numbers
# from those files (never by hand). Table III also gets `eqbench encoder table` (its own table3.md).
# Usage: scripts/run_tables.sh PROFILE [TABLE...]
#   PROFILE  quick | standard | full (full is a cluster job: harness/slurm/submit.sh)
#   TABLE    table1_dfe table2_ctle_dfe table3_encoders ... table9_calibration (default: all nine)
# EQBENCH_JOBS (default 2) trials run at a time; EQBENCH_BUILD_DIR (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:?usage: scripts/run_tables.sh quick|standard|full [TABLE...]}"
shift
case "$profile" in quick | standard | full) ;; *)
  echo "run_tables.sh: error: unknown profile '$profile' (quick, standard or full)" >&2
  exit 2
  ;;
esac
tables=("$@")
if [[ ${#tables[@]} -eq 0 ]]; then
  tables=(table1_dfe table2_ctle_dfe table3_encoders table4_distributional table5_risk table6_distance
    table7_generalization table8_robustness table9_calibration)
fi
for table in "${tables[@]}"; do
  if [[ ! -f "harness/experiments/${table}.toml" ]]; then
    echo "run_tables.sh: error: no experiment file harness/experiments/${table}.toml" >&2
    exit 2
  fi
done
EQBENCH="${EQBENCH_BUILD_DIR:-build}/bin/eqbench"
jobs="${EQBENCH_JOBS:-2}"
commit="$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
if ! git diff --quiet HEAD -- 2>/dev/null; then commit="${commit}+changes"; fi
cpu_model="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
cores="$(nproc)"
memory_gib="$(awk '/MemTotal/ {printf "%.0f", $2 / 1048576}' /proc/meminfo)"
load() { cut -d' ' -f1 /proc/loadavg; }

for table in "${tables[@]}"; do
  out="results/${profile}/runs/${table}"
  resumed=false
  [[ -f "$out/results.db" ]] && resumed=true
  mkdir -p "$out"
  started="$(date -u +%Y-%m-%dT%H:%M:%SZ)"
  load_start="$(load)"
  # bash's time counts the CPU of every waited-for descendant: eqbench and its worker processes.
  TIMEFORMAT='%R %U %S'
  { time "$EQBENCH" run "harness/experiments/${table}.toml" --profile "$profile" --out "$out" --jobs "$jobs" \
    --rerun-changed 2>&3; } 3>&2 2> "$out/.time"
  read -r wall user sys < "$out/.time"
  rm -f "$out/.time"
  printf '{"table": "%s", "profile": "%s", "wall_s": %s, "cpu_s": %s, "jobs": %s, "resumed": %s, "started": "%s", "load_start": %s, "load_end": %s, "commit": "%s", "cpu": "%s", "cores": %s, "memory_gib": %s}\n' \
    "$table" "$profile" "$wall" "$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%.2f", u + s}')" "$jobs" "$resumed" \
    "$started" "$load_start" "$(load)" "$commit" "$cpu_model" "$cores" "$memory_gib" > "$out/timing.json.tmp"
  mv "$out/timing.json.tmp" "$out/timing.json"
  if [[ "$table" == table3_encoders ]]; then "$EQBENCH" encoder table "$out"; fi
  # The dataset's units as `data info` sees them (pass rates, label flips), for docs/datasets.md.
  if [[ -f "$out/dataset/manifest.toml" ]]; then
    "$EQBENCH" data info "$out/dataset" | sed "s|^$out/dataset|the dataset of $table ($profile)|" > "$out/data-info.txt"
  fi
done

stores=()
for dir in results/"${profile}"/runs/*/; do
  [[ -f "${dir}results.db" ]] && stores+=("${dir%/}")
done
"$EQBENCH" report "${stores[@]}" --out "results/${profile}/tables"
echo "run_tables.sh: ${profile}: results/${profile}/tables/index.md; then: python3 scripts/docs_numbers.py write"
