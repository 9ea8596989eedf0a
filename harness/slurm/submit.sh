#!/usr/bin/env bash
# Submits an eqbench experiment to Slurm: a job array with one shard per task
# (eqbench-array.sbatch) and a merge job that runs once every task has succeeded
# (eqbench-merge.sbatch). See docs/cluster.md.
#
#   harness/slurm/submit.sh --shards N [--profile NAME] [options] EXPERIMENT.toml DIR [-- eqbench run options]
#
# Task k writes DIR/shard-k (eqbench run --shard k/N), the merge job writes DIR/results.db,
# the logs go to DIR/logs. Submitting again with --array K resumes the listed shards and merges again.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: submit.sh --shards N [options] EXPERIMENT.toml DIR [-- eqbench run options]

  --shards N        number of shards (array tasks 1..N run eqbench run --shard k/N)
  --profile NAME    the experiment's [profile.NAME] (eqbench run --profile), for the dry run
                    and every task: quick or full for the paper's tables
  --array LIST      the array tasks to submit (default 1-N): 2 or 2,5-7 resumes those shards,
                    1-N%10 runs at most 10 at a time
  --cpus C          CPUs per shard task (--cpus-per-task; default 1); trials at a time: C
  --jobs J          trials at a time per shard (eqbench run --jobs; default C), each worker
                    then gets C/J threads (OMP_NUM_THREADS and friends)
  --eqbench PATH    the eqbench binary, on a filesystem every node sees
                    (default: $EQBENCH, else eqbench on PATH, else build/bin/eqbench of this checkout)
  --sbatch OPTION   an sbatch option for both jobs, e.g. --sbatch --partition=cpu (repeatable)
  --no-check        skip the dry run that validates the experiment before submitting
EOF
}

die() { echo "submit.sh: $*" >&2; exit 2; }

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
shards="" profile="" array="" cpus=1 jobs="" eqbench="${EQBENCH:-}" check=1
sbatch_options=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --shards) shards=${2:?--shards needs a value}; shift 2 ;;
    --profile) profile=${2:?--profile needs a value}; shift 2 ;;
    --array) array=${2:?--array needs a value}; shift 2 ;;
    --cpus) cpus=${2:?--cpus needs a value}; shift 2 ;;
    --jobs) jobs=${2:?--jobs needs a value}; shift 2 ;;
    --eqbench) eqbench=${2:?--eqbench needs a value}; shift 2 ;;
    --sbatch) sbatch_options+=("${2:?--sbatch needs a value}"); shift 2 ;;
    --no-check) check=0; shift ;;
    -h|--help) usage; exit 0 ;;
    --) break ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) break ;;
  esac
done
[[ $# -ge 2 ]] || { usage >&2; exit 2; }
experiment=$1 dir=$2
shift 2
if [[ $# -gt 0 ]]; then
  [[ $1 == "--" ]] || die "unexpected argument '$1' (eqbench run options go after --)"
  shift
fi
run_options=("$@")

[[ $shards =~ ^[1-9][0-9]*$ ]] || die "--shards must be a positive integer, got '${shards}'"
[[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus must be a positive integer, got '$cpus'"
[[ -z $jobs || $jobs =~ ^[1-9][0-9]*$ ]] || die "--jobs must be a positive integer, got '$jobs'"
[[ -z $array || $array =~ ^[0-9,%-]+$ ]] || die "--array takes array indices like 2, 2,5-7 or 1-100%10, got '$array'"
for option in "${run_options[@]}"; do
  case $option in
    --out|--out=*|--shard|--shard=*|--jobs|--jobs=*|--dry-run)
      die "'$option' is set by the array script, not after --" ;;
    --profile|--profile=*)
      die "'$option' is an option of submit.sh: give --profile NAME before EXPERIMENT.toml" ;;
  esac
done
[[ -z $profile || $profile =~ ^[A-Za-z0-9_.-]+$ ]] || die "--profile takes a profile name like quick or full, got '$profile'"
[[ -z $profile ]] || run_options=(--profile "$profile" "${run_options[@]}")

if [[ -z $eqbench ]]; then
  eqbench=$(command -v eqbench || true)
  [[ -n $eqbench ]] || eqbench="$here/../../build/bin/eqbench"
fi
[[ -x $eqbench ]] || die "no eqbench binary at '$eqbench' (give --eqbench PATH)"
command -v sbatch >/dev/null || die "sbatch not found: run this on a Slurm login node"
eqbench=$(realpath "$eqbench")
[[ -f $experiment ]] || die "no experiment file '$experiment'"
experiment=$(realpath "$experiment")
mkdir -p "$dir/logs"
dir=$(realpath "$dir")

# A shard's cells depend on N: resuming shard k with another N would mix two partitions.
shards_file="$dir/shards"
if [[ -f $shards_file ]]; then
  previous=$(<"$shards_file")
  [[ $previous == "$shards" ]] || die "$dir was sharded $previous ways ($shards_file), not $shards"
fi

# Catch a bad experiment, plugin or flag here, not in N queued tasks.
if [[ $check -eq 1 ]]; then
  if ! check_output=$("$eqbench" run "$experiment" --out "$dir/shard-1" --shard "1/$shards" --dry-run \
                      "${run_options[@]}" 2>&1); then
    echo "$check_output" >&2
    die "the dry run of $experiment failed: nothing submitted"
  fi
fi
echo "$shards" >"$shards_file"

array_id=$(sbatch --parsable --array="${array:-1-$shards}" --chdir="$dir" --cpus-per-task="$cpus" \
                  --output="$dir/logs/shard-%a.%A.out" "${sbatch_options[@]}" "$here/eqbench-array.sbatch" \
                  "$eqbench" "$experiment" "$dir" "$shards" "${jobs:-auto}" "${run_options[@]}")
array_id=${array_id%%;*}
echo "array job $array_id: shards ${array:-1-$shards} of $shards of $experiment${profile:+ (profile $profile)} into $dir/shard-K"

# kill-on-invalid-dep: a failed shard cancels the merge instead of leaving it pending forever.
merge_id=$(sbatch --parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes --chdir="$dir" \
                  --output="$dir/logs/merge.%j.out" "${sbatch_options[@]}" "$here/eqbench-merge.sbatch" \
                  "$eqbench" "$dir" "$shards")
merge_id=${merge_id%%;*}
echo "merge job $merge_id: merges $dir/shard-1..$shards into $dir/results.db once job $array_id has succeeded"
echo "logs: $dir/logs"
