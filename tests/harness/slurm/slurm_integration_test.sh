#!/usr/bin/env bash
# Integration test of harness/slurm on a real single-node Slurm: starts munged, slurmctld and
# slurmd (Debian's munge and slurm-wlm) on localhost in a temporary folder with free ports,
# submits the smoke experiment (with an empty profile `ci`, passed as submit.sh --profile) as a
# 3-task job array with harness/slurm/submit.sh, waits (with a bound) for the array and the
# dependent merge job, and checks that
#   - array task k ran exactly the cells of --shard k/3 (the index-to-shard mapping),
#   - the merged store holds the same results as a single-machine run of the experiment,
#   - every task and the merged store ran the profile given to submit.sh, and a profile the
#     experiment lacks, or --profile after --, is refused before anything is submitted,
#   - resubmitting one shard (--array 2) after it lost a cell reruns only that cell, and the
#     merge job rebuilds the merged store, which again equals the single-machine run.
# Every daemon and job process it started is stopped on exit, also on failure; a daemon that
# does not start fails the test with the daemons' logs.
#
# usage: slurm_integration_test.sh EQBENCH SOURCE_DIR
set -euo pipefail

[[ $# -eq 2 ]] || { echo "usage: $0 EQBENCH SOURCE_DIR" >&2; exit 2; }
eqbench=$(realpath "$1")
source_dir=$(realpath "$2")
smoke="$source_dir/harness/experiments/smoke.toml"
readonly profile=ci
submit="$source_dir/harness/slurm/submit.sh"
readonly shards=3
readonly wait_s=${EQBENCH_SLURM_TEST_WAIT_S:-180}  # for the jobs of one submission
readonly start_s=30                                # for a daemon to come up

say() { echo "slurm test [${SECONDS} s]: $*"; }
fail() { echo "slurm test: FAIL: $*" >&2; exit 1; }

for tool in munged mungekey munge slurmctld slurmd sbatch squeue scontrol sinfo scancel sqlite3; do
  command -v "$tool" >/dev/null || fail "'$tool' not found: install munge, slurm-wlm and sqlite3 (scripts/setup.sh)"
done
[[ $(id -u) -eq 0 ]] || fail "slurmd must run as root to start jobs: run this test as root (as CI does)"

work=$(mktemp -d "${TMPDIR:-/tmp}/eqbench-slurm-test.XXXXXX")
chmod 755 "$work"  # munged requires a socket path that everyone can traverse
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log"
# The smoke experiment with an empty profile (it runs the file's own values under its own run_ids).
experiment="$work/smoke-$profile.toml"
{ cat "$smoke"; printf '\n[profile.%s]\n' "$profile"; } >"$experiment"
# Every process started from here on (daemons, slurmstepd, job processes) inherits this
# variable: the cleanup finds stragglers by it, and only those.
export EQBENCH_SLURM_TEST_MARK="$work"
export SLURM_CONF="$work/slurm.conf"
munged_pid="" slurmctld_pid="" slurmd_pid=""

print_logs() {
  local file
  for file in "$work"/log/* "$work"/run/logs/*; do
    [[ -f $file ]] || continue
    echo "----- $file (last 60 lines)"
    tail -n 60 "$file"
  done
}

stop_pid() {  # TERM, up to 10 s, then KILL
  local pid=$1
  [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null
  for _ in {1..100}; do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

cleanup() {
  local status=$?
  set +e
  if [[ -n $slurmctld_pid ]] && kill -0 "$slurmctld_pid" 2>/dev/null; then
    scancel --quiet --user="$(id -un)" 2>/dev/null
    for _ in {1..50}; do [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break; sleep 0.2; done
  fi
  stop_pid "$slurmd_pid"
  stop_pid "$slurmctld_pid"
  stop_pid "$munged_pid"
  # slurmstepd and job processes are not our children: find them by the mark in their environment.
  local proc pid
  for proc in /proc/[0-9]*; do
    pid=${proc#/proc/}
    [[ $pid -eq $$ ]] && continue
    if tr '\0' '\n' 2>/dev/null <"$proc/environ" | grep -qxF "EQBENCH_SLURM_TEST_MARK=$work"; then
      echo "slurm test: killing leftover process $pid: $(tr '\0' ' ' 2>/dev/null <"$proc/cmdline")" >&2
      kill -KILL "$pid" 2>/dev/null
    fi
  done
  if [[ $status -ne 0 ]]; then
    print_logs >&2
  fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT

# A TCP port nobody listens on or uses (checked against the kernel's socket tables).
free_port() {
  local port hex
  for _ in {1..200}; do
    port=$((20000 + RANDOM % 40000))
    [[ $port -ne ${1:-0} ]] || continue
    printf -v hex '%04X' "$port"
    if ! awk 'NR > 1 { print $2 }' /proc/net/tcp /proc/net/tcp6 2>/dev/null | grep -qi ":$hex\$"; then
      echo "$port"
      return
    fi
  done
  fail "no free TCP port found"
}

alive_or_fail() {
  local name pid
  for name in munged slurmctld slurmd; do
    pid=${name}_pid
    [[ -z ${!pid} ]] || kill -0 "${!pid}" 2>/dev/null || fail "$name (pid ${!pid}) died"
  done
}

# --- munge: its own key, socket and files
mungekey --create --keyfile="$work/munge/munge.key" >/dev/null
chmod 755 "$work/munge"
munge_socket="$work/munge/munge.socket"
munged --foreground --socket="$munge_socket" --key-file="$work/munge/munge.key" \
       --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/munged.seed" \
       --log-file="$work/log/munged.log" 2>"$work/log/munged.stderr" &
munged_pid=$!
for ((i = 0; i < start_s * 10; ++i)); do
  munge --no-input --socket="$munge_socket" >/dev/null 2>&1 && break
  alive_or_fail
  sleep 0.1
done
munge --no-input --socket="$munge_socket" >/dev/null || fail "munged did not answer on $munge_socket"

# --- slurm.conf: this machine's CPUs and memory as one node named localhost
hardware=$(slurmd -C | head -n 1)
[[ $hardware == NodeName=* ]] || fail "unexpected 'slurmd -C' output: $hardware"
hardware=${hardware#NodeName=* }
ctld_port=$(free_port)
slurmd_port=$(free_port "$ctld_port")
: >"$work/plugstack.conf"  # no site SPANK plugins
controller=$(uname -n)  # slurmctld runs only on a host named in SlurmctldHost
controller=${controller%%.*}
cat >"$SLURM_CONF" <<EOF
ClusterName=eqbenchtest
SlurmctldHost=$controller(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmdLogFile=$work/log/slurmd.log
PlugStackConfig=$work/plugstack.conf
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=5
MinJobAge=900
NodeName=localhost NodeAddr=127.0.0.1 $hardware State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

# --- the Slurm daemons, in the foreground of their own background processes
slurmctld -D -f "$SLURM_CONF" 2>"$work/log/slurmctld.stderr" &
slurmctld_pid=$!
slurmd -D -N localhost -f "$SLURM_CONF" 2>"$work/log/slurmd.stderr" &
slurmd_pid=$!
for ((i = 0; i < start_s * 5; ++i)); do
  [[ $(sinfo -h -n localhost -o %T 2>/dev/null) == idle ]] && break
  alive_or_fail
  sleep 0.2
done
[[ $(sinfo -h -n localhost -o %T 2>/dev/null) == idle ]] ||
  fail "node localhost is not idle after ${start_s} s: $(sinfo -N 2>&1)"
say "single-node Slurm up (ports $ctld_port, $slurmd_port; $hardware)"

# Waits until jobs $@ have left the queue, then checks that every record (array tasks
# included) completed with exit code 0; `expected` is the number of records.
wait_for_jobs() {
  local expected=$1 ids records
  shift
  ids=$(IFS=,; echo "$*")
  local deadline=$((SECONDS + wait_s))
  while [[ -n $(squeue -h -j "$ids" -o %i 2>/dev/null) ]]; do
    ((SECONDS < deadline)) || fail "jobs $ids still in the queue after ${wait_s} s: $(squeue 2>&1)"
    alive_or_fail
    sleep 0.5
  done
  records=$(for id in "$@"; do scontrol -o show job "$id"; done)
  [[ $(grep -c . <<<"$records") -eq $expected ]] || fail "expected $expected job records for $ids, got: $records"
  if grep -v 'JobState=COMPLETED .*ExitCode=0:0' <<<"$records"; then
    fail "a job of $ids did not complete with exit code 0 (above)"
  fi
}

# The run_ids that `--shard k/n` runs, from the dry run's matrix (rows whose status is `run`).
shard_run_ids() {
  "$eqbench" run "$experiment" --profile "$profile" --out "$work/dry" --shard "$1" --dry-run |
    awk '$1 ~ /^[0-9]+$/ && $NF == "run" { print $2 }' | sort
}

# Everything stored that must not depend on where and how the cells ran: the experiment, the
# dataset's checksum, every trial and every per-window result (timings and dates left out;
# quote() writes a REAL with the digits that read back to the same double).
stored_results() {
  sqlite3 -batch -noheader -separator ' | ' "$1/results.db" <<'EOF'
SELECT 'run', experiment_name, experiment_sha256 FROM run;
SELECT DISTINCT 'dataset', value FROM provenance WHERE key = 'dataset_checksum';
SELECT 'trial', run_id, method_label, plugin, options_json, equalizer, evaluator, scoring_evaluator, data_split,
       repetition, seed, status, error, evaluations FROM trial ORDER BY run_id;
SELECT 'window', run_id, unit, offset, quote(raw_area_mv_ps), quote(equalized_area_mv_ps),
       quote(improvement_percent), raw_mask_pass, equalized_mask_pass, quote(params), evaluations
  FROM window_result ORDER BY run_id, unit, offset;
SELECT 'curve', run_id, metric, step, quote(value) FROM training_curve ORDER BY run_id, metric, step;
EOF
}

expect_merged_equals_single() {
  stored_results "$work/run" >"$work/merged.txt"
  if ! diff "$work/single.txt" "$work/merged.txt" >"$work/diff.txt"; then
    head -n 40 "$work/diff.txt" >&2
    fail "$1: the merged store differs from the single-machine run (diff above: < single, > merged)"
  fi
}

# submit.sh --shards 3 $@ for the experiment into $work/run; sets array_job and merge_job.
submit_jobs() {
  local submission
  submission=$(bash "$submit" --shards "$shards" --profile "$profile" "$@" --eqbench "$eqbench" "$experiment" "$work/run")
  echo "$submission"
  array_job=$(sed -n 's/^array job \([0-9]*\):.*/\1/p' <<<"$submission")
  merge_job=$(sed -n 's/^merge job \([0-9]*\):.*/\1/p' <<<"$submission")
  [[ -n $array_job && -n $merge_job ]] || fail "no job ids in the output of submit.sh"
}

# --- a profile the experiment lacks, and --profile after --: refused, nothing submitted
for refused in "--profile nosuch" "-- --profile $profile"; do
  status=0 expected="no profile 'nosuch'"
  # shellcheck disable=SC2086  # the words of $refused are the arguments
  if [[ $refused == --\ * ]]; then
    expected="is an option of submit.sh"
    bash "$submit" --shards "$shards" --eqbench "$eqbench" "$experiment" "$work/refused" $refused \
      >"$work/log/refused.log" 2>&1 || status=$?
  else
    bash "$submit" --shards "$shards" $refused --eqbench "$eqbench" "$experiment" "$work/refused" \
      >"$work/log/refused.log" 2>&1 || status=$?
  fi
  [[ $status -eq 2 ]] || fail "submit.sh $refused exited $status, expected 2: $(cat "$work/log/refused.log")"
  grep -qF "$expected" "$work/log/refused.log" || fail "submit.sh $refused: no '$expected' in: $(cat "$work/log/refused.log")"
  [[ -z $(squeue -h -o %i) ]] || fail "submit.sh $refused submitted jobs: $(squeue 2>&1)"
done
say "submit.sh refused a missing profile and --profile after -- without submitting"

# --- the array and its merge job
submit_jobs

# The same experiment on one machine, while Slurm runs the array.
"$eqbench" run "$experiment" --profile "$profile" --out "$work/single" --jobs 2 >"$work/log/single-run.log" 2>&1 ||
  fail "the single-machine run failed: $(tail -n 5 "$work/log/single-run.log")"
stored_results "$work/single" >"$work/single.txt"

wait_for_jobs $((shards + 1)) "$array_job" "$merge_job"
say "array job $array_job and merge job $merge_job completed"

cells=$(sqlite3 "$work/single/results.db" "SELECT count(*) FROM trial WHERE status = 'ok'")
matrix=$("$eqbench" run "$experiment" --profile "$profile" --out "$work/dry" --dry-run | sed -n 's/^cells: \([0-9]*\).*/\1/p')
[[ $cells -gt 0 && $cells -eq $matrix ]] || fail "the single-machine run stored $cells ok trials of a $matrix-cell matrix"
[[ $(grep -c '^window ' "$work/single.txt") -gt 0 ]] || fail "the single-machine run stored no window results"

for ((k = 1; k <= shards; ++k)); do
  shard_dir="$work/run/shard-$k"
  [[ -f $shard_dir/results.db ]] || fail "array task $k wrote no $shard_dir/results.db"
  diff <(shard_run_ids "$k/$shards") <(sqlite3 "$shard_dir/results.db" "SELECT run_id FROM trial ORDER BY run_id") ||
    fail "array task $k did not store exactly the cells of --shard $k/$shards (diff above)"
  shard_value=$(sqlite3 "$shard_dir/results.db" "SELECT DISTINCT value FROM provenance WHERE key = 'shard'")
  [[ $shard_value == "$k/$shards" ]] || fail "array task $k ran as shard '$shard_value', not $k/$shards"
  profile_value=$(sqlite3 "$shard_dir/results.db" "SELECT DISTINCT value FROM provenance WHERE key = 'profile'")
  [[ $profile_value == "$profile" ]] || fail "array task $k ran profile '$profile_value', not $profile"
done
expect_merged_equals_single "after the array"
[[ $(sqlite3 "$work/run/results.db" "SELECT DISTINCT value FROM provenance WHERE key = 'profile'") == "$profile" ]] ||
  fail "the merged store does not record profile $profile"
grep -qF "shards: 1/3, 2/3, 3/3" "$work/run/logs/merge.$merge_job.out" ||
  fail "the merge job's log lacks the status of the merged store"
say "each task ran its shard; merged store = single-machine run ($cells trials)"

# --- resume: shard 2 lost a cell (as a task killed mid-cell leaves it); so does the old merge
lost=$(shard_run_ids "2/$shards" | head -n 1)
lose_cell() {
  sqlite3 "$1/results.db" "DELETE FROM window_result WHERE run_id = '$lost';
    UPDATE trial SET status = 'incomplete', error = 'killed by the test', finished_at = NULL WHERE run_id = '$lost';"
}
lose_cell "$work/run/shard-2"
lose_cell "$work/run"
submit_jobs --array 2
wait_for_jobs 2 "$array_job" "$merge_job"
shard2_cells=$(shard_run_ids "2/$shards" | grep -c .)
summary="$shard2_cells cells in shard 2/$shards: $((shard2_cells - 1)) already finished, 1 ok, 0 failed"
grep -qF "$summary" "$work/run/logs/shard-2.$array_job.out" ||
  fail "the resumed task did not rerun just the lost cell ('$summary' not in its log)"
expect_merged_equals_single "after resuming shard 2"
say "resubmitted shard 2 reran only its lost cell; the new merge equals the single-machine run"
say "PASS"
