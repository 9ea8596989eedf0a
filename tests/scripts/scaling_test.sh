#!/usr/bin/env bash
# Test of scripts/scaling.sh at a tiny size (seconds): the CSV, JSON, gnuplot data and figures it
# writes agree with each other and with the run stores it leaves in DIR/runs, and bad arguments
# give a one-line error and exit status 2 before anything runs.
#
# usage: scaling_test.sh EQBENCH SOURCE_DIR
set -euo pipefail

[[ $# -eq 2 ]] || { echo "usage: $0 EQBENCH SOURCE_DIR" >&2; exit 2; }
eqbench=$(realpath "$1")
script="$(realpath "$2")/scripts/scaling.sh"
fail() { echo "scaling test: FAIL: $*" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/eqbench-scaling-test.XXXXXX")
trap 'rm -rf "$work"' EXIT

# Bad arguments: one line on stderr naming the option, status 2, no output folder.
for bad in "--windows 0" "--windows 1,x" "--windows 2,2" "--jobs 0" "--repetitions -1" "--budget 1.5" \
           "--equalizer ffe" "--frobnicate 1"; do
  status=0
  # shellcheck disable=SC2086  # the words of $bad are the arguments
  "$script" --eqbench "$eqbench" --out "$work/bad" $bad >"$work/stdout" 2>"$work/stderr" || status=$?
  [[ $status -eq 2 ]] || fail "'$bad' exited $status, expected 2"
  [[ $(wc -l <"$work/stderr") -eq 1 ]] || fail "'$bad' printed $(wc -l <"$work/stderr") lines on stderr, expected 1"
  grep -q "^scaling.sh: .*${bad%% *}" "$work/stderr" || fail "'$bad': the error names no option: $(cat "$work/stderr")"
  [[ ! -e $work/bad ]] || fail "'$bad' created the output folder"
done
status=0
"$script" --eqbench "$work/no-such-eqbench" --out "$work/bad" 2>"$work/stderr" || status=$?
[[ $status -eq 2 ]] && grep -q "no eqbench binary" "$work/stderr" || fail "a missing binary: status $status, $(cat "$work/stderr")"

# A tiny study: 2 window counts x 2 job counts, 2 trials of random search each.
out="$work/study"
"$script" --eqbench "$eqbench" --out "$out" --windows 3,1 --jobs 1,2 --repetitions 2 --budget 10 \
          --method random >"$work/log" 2>&1 || { cat "$work/log"; fail "scaling.sh failed"; }

csv="$out/scaling.csv"
[[ $(head -1 "$csv") == "windows,jobs,trials,windows_scored,wall_s,cpu_s,optimize_s,trial_s,load1_before,load1_after" ]] ||
  fail "CSV header: $(head -1 "$csv")"
[[ $(tail -n +2 "$csv" | cut -d, -f1,2 | tr '\n' ' ') == "3,1 3,2 1,1 1,2 " ]] ||
  fail "CSV rows are not windows x jobs in the order given: $(tail -n +2 "$csv" | cut -d, -f1,2 | tr '\n' ' ')"
while IFS=, read -r windows jobs trials scored wall cpu optimize trial before after; do
  point="windows $windows, --jobs $jobs"
  [[ $trials -eq 2 && $scored -eq $((2 * windows)) ]] || fail "$point: $trials trials, $scored windows scored"
  # The store of the point, read here independently of the script.
  db="$out/runs/w$windows-j$jobs/results.db"
  [[ $(sqlite3 "$db" "SELECT count(*) FROM window_result WHERE evaluations <= 10") -eq $scored ]] ||
    fail "$point: the store does not hold $scored windows within the budget"
  [[ $(sqlite3 "$db" "SELECT count(DISTINCT seed) FROM trial WHERE status = 'ok'") -eq 2 ]] || fail "$point: seeds"
  awk -v w="$wall" -v c="$cpu" -v o="$optimize" -v t="$trial" -v j="$jobs" -v b="$before" -v a="$after" 'BEGIN {
        ok = w > 0 && c > 0 && o > 0 && o <= t && t <= w * j + 0.01 && b >= 0 && a >= 0; exit !ok }' ||
    fail "$point: times out of order (wall $wall, cpu $cpu, optimize $optimize, trial $trial, load $before $after)"
done < <(tail -n +2 "$csv")

# The JSON holds the CSV's rows (SQLite's JSON functions read it) and the machine context.
json="$out/scaling.json"
query() { sqlite3 :memory: "SELECT $1 FROM (SELECT readfile('$json') AS j)"; }
[[ $(query "json_valid(j)") -eq 1 ]] || fail "scaling.json is not valid JSON"
[[ $(query "json_array_length(j, '\$.rows')") -eq 4 ]] || fail "scaling.json has not 4 rows"
[[ $(query "json_extract(j, '\$.context.cpus')") -eq $(nproc) ]] || fail "scaling.json: context.cpus"
[[ $(query "json_extract(j, '\$.context.method') || ' ' || json_extract(j, '\$.context.budget')") == "random 10" ]] ||
  fail "scaling.json: context method and budget"
row=2
while IFS=, read -r windows jobs trials scored wall cpu rest; do
  got=$(query "json_extract(j, '\$.rows[$((row - 2))].windows') || ',' || json_extract(j, '\$.rows[$((row - 2))].jobs') || ',' ||
               json_extract(j, '\$.rows[$((row - 2))].windows_scored') || ',' || json_extract(j, '\$.rows[$((row - 2))].wall_s')")
  [[ $got == "$windows,$jobs,$scored,$(awk -v w="$wall" 'BEGIN { print w + 0 }')" ]] ||
    fail "scaling.json row $((row - 2)) is '$got', the CSV's is '$windows,$jobs,$scored,$wall'"
  row=$((row + 1))
done < <(tail -n +2 "$csv")

# The gnuplot data: one block per --jobs value, its windows in the order given.
[[ $(grep -c '^# jobs ' "$out/scaling.dat") -eq 2 ]] || fail "scaling.dat has not one block per --jobs value"
[[ $(awk '/^# jobs 2/ { b = 1; next } b && NF == 6 { printf "%s ", $1 }' "$out/scaling.dat") == "3 1 " ]] ||
  fail "scaling.dat's --jobs 2 block"
[[ $(head -c 8 "$out/scaling.png" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "scaling.png is not a PNG"
grep -q '<svg' "$out/scaling.svg" || fail "scaling.svg is not an SVG"
(cd "$out" && gnuplot -e "output_stem='redrawn'" scaling.gp) || fail "scaling.gp does not redraw"
[[ -s $out/redrawn.png && -s $out/redrawn.svg ]] || fail "scaling.gp wrote no redrawn figures"
echo "scaling test: ok"
