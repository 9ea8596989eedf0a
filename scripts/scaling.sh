#!/usr/bin/env bash
# Scaling study (docs/timing.md, "Scaling"): the wall and CPU time of `eqbench run` against the
# number of windows per trial and against --jobs, on one generated dataset, with the load
# average beside every point. Writes DIR/scaling.csv, DIR/scaling.json, and the figure
# DIR/scaling.{png,svg} drawn by DIR/scaling.gp from DIR/scaling.dat (gnuplot, like the
# report's figures: edit the script or the data and run `gnuplot scaling.gp` in DIR).
#
#   scripts/scaling.sh [--out DIR] [--eqbench PATH] [--windows 1,4,16,64,256] [--jobs 1,2]
#                      [--repetitions 4] [--budget 1000] [--method pso] [--equalizer dfe4]
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scaling.sh [options]

  --out DIR          output folder (default results/scaling); its runs/ is rewritten
  --eqbench PATH     the eqbench binary (default: build/bin/eqbench of this checkout)
  --windows LIST     windows per trial, comma-separated (default 1,4,16,64,256)
  --jobs LIST        eqbench run --jobs values, comma-separated (default 1,2)
  --repetitions N    trials per point: the experiment's seeds (default 4)
  --budget N         objective evaluations per window (default 1000)
  --method PLUGIN    the search plugin every trial runs, default options (default pso)
  --equalizer NAME   dfe4 or ctle-dfe4 (default dfe4)
EOF
}

die() { echo "scaling.sh: $*" >&2; exit 2; }

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/results/scaling" eqbench="$root/build/bin/eqbench"
windows_list=1,4,16,64,256 jobs_list=1,2 repetitions=4 budget=1000 method=pso equalizer=dfe4
while [[ $# -gt 0 ]]; do
  case $1 in
    --out) out=${2:?--out needs a value}; shift 2 ;;
    --eqbench) eqbench=${2:?--eqbench needs a value}; shift 2 ;;
    --windows) windows_list=${2:?--windows needs a value}; shift 2 ;;
    --jobs) jobs_list=${2:?--jobs needs a value}; shift 2 ;;
    --repetitions) repetitions=${2:?--repetitions needs a value}; shift 2 ;;
    --budget) budget=${2:?--budget needs a value}; shift 2 ;;
    --method) method=${2:?--method needs a value}; shift 2 ;;
    --equalizer) equalizer=${2:?--equalizer needs a value}; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done

positive_list() {  # NAME VALUE: a comma-separated list of distinct positive integers
  [[ $2 =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] || die "$1 takes positive integers like 1,8,32, got '$2'"
  local sorted
  sorted=$(tr , '\n' <<<"$2" | sort -n | uniq -d)
  [[ -z $sorted ]] || die "$1 lists $sorted twice"
}
positive_list --windows "$windows_list"
positive_list --jobs "$jobs_list"
[[ $repetitions =~ ^[1-9][0-9]*$ ]] || die "--repetitions must be a positive integer, got '$repetitions'"
[[ $budget =~ ^[1-9][0-9]*$ ]] || die "--budget must be a positive integer, got '$budget'"
[[ $equalizer == dfe4 || $equalizer == ctle-dfe4 ]] || die "--equalizer must be dfe4 or ctle-dfe4, got '$equalizer'"
[[ $method =~ ^[A-Za-z0-9_-]+$ ]] || die "--method must be a plugin name, got '$method'"
[[ -x $eqbench ]] || die "no eqbench binary at '$eqbench' (build first, or give --eqbench PATH)"
command -v sqlite3 >/dev/null || die "sqlite3 not found (scripts/setup.sh installs it)"
command -v gnuplot >/dev/null || die "gnuplot not found (scripts/setup.sh installs it)"
IFS=, read -r -a windows_values <<<"$windows_list"
IFS=, read -r -a jobs_values <<<"$jobs_list"

# Windows of 10,000 samples every 1,000 samples: unit 2 must hold the largest count.
length=10000 stride=1000
max_windows=$(tr , '\n' <<<"$windows_list" | sort -n | tail -1)
samples=$((length + (max_windows - 1) * stride))

mkdir -p "$out"
out=$(cd "$out" && pwd)
rm -rf "$out/runs"
mkdir -p "$out/runs"
dataset="$out/runs/dataset"
"$eqbench" data generate --out "$dataset" --units 2 --samples-per-unit "$samples" --seed 1 >/dev/null

load1() { cut -d' ' -f1 /proc/loadavg; }
cpus=$(nproc)
cpu_model=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1)
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)

csv="$out/scaling.csv"
echo "windows,jobs,trials,windows_scored,wall_s,cpu_s,optimize_s,trial_s,load1_before,load1_after" >"$csv"
for windows in "${windows_values[@]}"; do
  experiment="$out/runs/w$windows.toml"
  cat >"$experiment" <<EOF
# Written by scripts/scaling.sh: $repetitions trials of $method on $windows window(s) of unit 2.
name = "scaling-w$windows"
master_seed = 1
repetitions = $repetitions
equalizers = ["$equalizer"]
budget = $budget
baseline = "$method"
require_plugins = true

[dataset]
path = "dataset"

[windows]
length = $length
stride = $stride
count = $windows

[[split]]
label = "scaling"
train_units = [1]
test_units = [2]

[[method]]
plugin = "$method"
label = "$method"
EOF
  for jobs in "${jobs_values[@]}"; do
    run="$out/runs/w$windows-j$jobs"
    before=$(load1)
    # bash's time: wall, and the user + system CPU of eqbench and the workers it waited for.
    if ! timing=$( { TIMEFORMAT='%3R %3U %3S'; time "$eqbench" run "$experiment" --out "$run" --jobs "$jobs" \
                     >"$run.log" 2>&1; } 2>&1 ); then
      die "eqbench run of $experiment with --jobs $jobs failed: $(tail -1 "$run.log") (log: $run.log)"
    fi
    after=$(load1)
    read -r wall user system <<<"$timing"
    # From the store: the windows scored, the runner's optimize time (the tables' time_us) and
    # the trials' own wall time (fit, tasks, optimize, truth scoring), summed over trials.
    read -r trials scored optimize_s trial_s < <(sqlite3 -separator ' ' "$run/results.db" \
      "SELECT (SELECT count(*) FROM trial WHERE status = 'ok'), count(*), printf('%.6f', sum(time_us) / 1e6),
              (SELECT printf('%.6f', sum(total_time_s)) FROM trial WHERE status = 'ok') FROM window_result")
    ((trials == repetitions)) || die "$run: $trials ok trials, expected $repetitions (log: $run.log)"
    ((scored == repetitions * windows)) || die "$run: $scored windows scored, expected $((repetitions * windows))"
    cpu=$(awk -v u="$user" -v s="$system" 'BEGIN { printf "%.3f", u + s }')
    echo "$windows,$jobs,$trials,$scored,$wall,$cpu,$optimize_s,$trial_s,$before,$after" >>"$csv"
    echo "windows $windows, --jobs $jobs: $wall s wall, $cpu s CPU, load $before -> $after"
  done
done

# JSON: the context and the rows of the CSV.
{
  printf '{\n  "context": {"date": "%s", "cpus": %d, "cpu_model": "%s", "eqbench": "%s",\n' \
    "$started" "$cpus" "$cpu_model" "$("$eqbench" --version | head -1)"
  printf '              "method": "%s", "equalizer": "%s", "budget": %d, "repetitions": %d,\n' \
    "$method" "$equalizer" "$budget" "$repetitions"
  printf '              "window_samples": %d, "window_stride": %d, "load_avg_end": "%s"},\n' \
    "$length" "$stride" "$(cut -d' ' -f1-3 /proc/loadavg)"
  echo '  "rows": ['
  tail -n +2 "$csv" | awk -F, 'BEGIN { n = 0 }
    { printf "%s    {\"windows\": %s, \"jobs\": %s, \"trials\": %s, \"windows_scored\": %s, \"wall_s\": %s, \"cpu_s\": %s, \"optimize_s\": %s, \"trial_s\": %s, \"load1_before\": %s, \"load1_after\": %s}", (n++ ? ",\n" : ""), $1, $2, $3, $4, $5, $6, $7, $8, $9, $10 }
    END { print "" }'
  echo '  ]'
  echo '}'
} >"$out/scaling.json"

# The figure: wall time against windows per trial, one line per --jobs value (data blocks).
dat="$out/scaling.dat"
{
  echo "# scripts/scaling.sh, $started, $cpus CPU(s) ($cpu_model); $method, $equalizer, budget $budget, $repetitions trials per point"
  echo "# windows wall_s cpu_s optimize_s load1_before load1_after  (one block per --jobs value)"
  for jobs in "${jobs_values[@]}"; do
    echo "# jobs $jobs"
    awk -F, -v j="$jobs" 'NR > 1 && $2 == j { print $1, $5, $6, $7, $9, $10 }' "$csv"
    printf '\n\n'
  done
} >"$dat"
loads=$(awk -F, 'NR > 1 { if (min == "" || $9 < min) min = $9; if ($10 > max) max = $10 }
                 END { printf "%s-%s", min, max }' "$csv")
{
  echo "# scaling: wall time of eqbench run against windows per trial and --jobs (scripts/scaling.sh)."
  echo "# Redraw with \`gnuplot scaling.gp\` in this folder: it reads scaling.dat and writes scaling.png and scaling.svg."
  echo 'if (!exists("output_stem")) output_stem = "scaling"'
  echo 'do for [format in "png svg"] {'
  echo '  reset'
  echo '  if (format eq "png") {'
  echo '    set terminal pngcairo size 800,500 font "DejaVu Sans,10" noenhanced background rgb "white"'
  echo '  } else {'
  echo '    set terminal svg size 800,500 font "DejaVu Sans,10" noenhanced background rgb "white"'
  echo '  }'
  echo '  set output output_stem.".".format'
  echo "  set title \"eqbench run: $repetitions trials of $method ($equalizer, budget $budget) on $cpus CPU(s); 1-min load $loads\""
  echo '  set xlabel "windows per trial"'
  echo '  set ylabel "time (s)"'
  echo '  set logscale xy'
  echo '  set grid lc rgb "#E6E6E6"'
  echo '  set key left top'
  colors=("#0072B2" "#D55E00" "#009E73" "#CC79A7" "#E69F00" "#56B4E9")
  plots=()
  for i in "${!jobs_values[@]}"; do
    c=${colors[$((i % ${#colors[@]}))]}
    plots+=("\"scaling.dat\" index $i using 1:2 with linespoints lw 2 pt 7 lc rgb \"$c\" title \"wall, --jobs ${jobs_values[$i]}\"")
    plots+=("\"scaling.dat\" index $i using 1:3 with linespoints lw 1 dt 2 pt 6 lc rgb \"$c\" title \"CPU, --jobs ${jobs_values[$i]}\"")
  done
  joined=$(printf '%s, \\\n       ' "${plots[@]}")
  echo "  plot ${joined%, \\*}"
  echo '}'
} >"$out/scaling.gp"
(cd "$out" && gnuplot scaling.gp)
echo "wrote $csv, $out/scaling.json and $out/scaling.{png,svg} (script $out/scaling.gp)"
