#!/usr/bin/env bash
# Tables I and II on the five shared real channels (harness/experiments/table1_real.toml and
# table2_real.toml): runs both with one profile, reports them into results/real-PROFILE/tables,
# and writes the report's tables and what they cost into docs/reproduce.md between the markers
# "real-tables:begin"/"real-tables:end" (so no number there is copied by hand).
# Usage: scripts/real_tables.sh [quick|standard]   (default quick; EQBENCH_JOBS workers, default 1)
# Skipped with one line when ../shared/channels is absent (the files are read in place, never copied).
# EQBENCH_NO_BUILD=1 uses the existing build instead of running scripts/build.sh first;
# EQBENCH_EXPERIMENTS=DIR runs the experiment files of DIR (another checkout's harness/experiments,
# e.g. from a git worktree that has no ../shared beside it).
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:-quick}"
experiments="${EQBENCH_EXPERIMENTS:-harness/experiments}"
channels="$experiments/../../../shared/channels"  # where the files' `channels` point
if [[ ! -d "$channels" ]]; then
  echo "real_tables.sh: skipped: $channels is absent (the real-channel tables read its Touchstone files in place)"
  exit 0
fi
[[ "${EQBENCH_NO_BUILD:-0}" == 1 ]] || bash scripts/build.sh
EQBENCH="${EQBENCH_BUILD_DIR:-build}/bin/eqbench"
jobs="${EQBENCH_JOBS:-1}"
root="results/real-${profile}"
stores=()
mkdir -p "$root/runs"
# Both tables at once, each with its own $jobs workers; each run's wall and CPU time is its own.
for table in table1_real table2_real; do
  out="$root/runs/$table"
  echo "running $table ($profile, --jobs $jobs): log in $out.log"
  (
    TIMEFORMAT="%R s wall, %U s user + %S s system CPU"
    { time "$EQBENCH" run "$experiments/${table}.toml" --profile "$profile" --out "$out" --jobs "$jobs" \
        --rerun-changed >"$out.log" 2>&1; } 2>"$out.cost.new"
    # A run with nothing left to run keeps the cost of the one that ran the cells.
    if grep -q ": 0 cells to run" "$out.log" && [[ -f "$out.cost" ]]; then rm "$out.cost.new"; else mv "$out.cost.new" "$out.cost"; fi
  ) &
  stores+=("$out")
done
failed=0
for pid in $(jobs -p); do wait "$pid" || failed=1; done
for out in "${stores[@]}"; do
  [[ $failed == 0 ]] || tail -n 5 "$out.log"
done
[[ $failed == 0 ]] || exit 1
costs=""
for out in "${stores[@]}"; do
  table=$(basename "$out")
  costs+="- \`${table}.toml\`: $(tail -n 1 "$out.cost") (\`eqbench run … --jobs ${jobs}\`, run at the same time as the other table; the CPU time includes the workers'; a resumed run counts only the cells it ran)"$'\n'
done
"$EQBENCH" report "${stores[@]}" --out "$root/tables"

section="$root/reproduce-section.md"
{
  echo "Written by \`scripts/real_tables.sh ${profile}\` at commit $(git rev-parse --short HEAD) on $(date -u '+%Y-%m-%d %H:%M UTC'),"
  echo "load average $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores at the end. Cost of each run:"
  echo
  printf '%s' "$costs"
  for name in table1-real table2-real; do
    echo
    echo "#### \`$name\` (${profile} profile): \`$root/tables/$name.md\`"
    echo
    # The report's own markdown, one heading level down so that it nests under this section, without
    # its tests and bootstrap intervals (they are in the report's file).
    awk '/^### (Tests against|95% confidence)/ { skipping = 1; next } /^#/ { skipping = 0 } !skipping' \
      "$root/tables/$name.md" | sed -e 's/^#/###/'
    echo
    echo "Paired tests and bootstrap intervals of \`$name\`: the report's \`$root/tables/$name.md\`."
  done
} >"$section"
awk -v section="$section" '
  /<!-- real-tables:begin -->/ { print; while ((getline line < section) > 0) print line; skipping = 1; next }
  /<!-- real-tables:end -->/ { skipping = 0 }
  !skipping { print }
' docs/reproduce.md >docs/reproduce.md.tmp && mv docs/reproduce.md.tmp docs/reproduce.md
echo "real-channel tables (${profile}): $root/tables/index.md; docs/reproduce.md updated"
