#!/usr/bin/env bash
# One shard of an eqbench experiment per task of a Slurm job array (docs/cluster.md).
# submit.sh submits it as
#
#   sbatch --array=1-N eqbench-array.sbatch EQBENCH EXPERIMENT DIR N JOBS [eqbench run options]
#
# and task k runs `eqbench run EXPERIMENT --shard k/N --out DIR/shard-k`: array indices are
# 1-based like --shard, and N is passed, not read from SLURM_ARRAY_TASK_COUNT, so that
# resubmitting one index (--array=k) with the same N resumes that shard. JOBS is the number of
# trials at a time (`auto`: one per allocated CPU); every worker gets CPUs/JOBS threads.
#SBATCH --job-name=eqbench-shard
#SBATCH --cpus-per-task=1
#SBATCH --hint=nomultithread
#SBATCH --signal=B:TERM@120
set -euo pipefail

if [[ $# -lt 5 ]]; then
  echo "eqbench-array.sbatch: usage: sbatch --array=1-N eqbench-array.sbatch EQBENCH EXPERIMENT DIR N JOBS [options]" >&2
  exit 2
fi
eqbench=$1 experiment=$2 dir=$3 shards=$4 jobs=$5
shift 5
task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task (SLURM_ARRAY_TASK_ID unset)}
if ! [[ $shards =~ ^[1-9][0-9]*$ ]] || ((task < 1 || task > shards)); then
  echo "eqbench-array.sbatch: array index $task is not a shard of 1..$shards (submit with --array=1-$shards)" >&2
  exit 2
fi

# Pinning: the allocation's CPUs are shared by JOBS worker processes; the libraries' own thread
# pools (OpenMP, BLAS, LibTorch's intra-op pool, which reads OMP_NUM_THREADS) must not
# oversubscribe them.
cpus=${SLURM_CPUS_PER_TASK:-1}
[[ $jobs == auto ]] && jobs=$cpus
threads=$((cpus / jobs))
((threads >= 1)) || threads=1
export OMP_NUM_THREADS=$threads MKL_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads
export OMP_PROC_BIND=false  # the workers are processes: binding each one's threads to the same cores would stack them

out="$dir/shard-$task"
echo "eqbench-array.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_$task on $(hostname): shard $task/$shards," \
     "$cpus CPU(s), --jobs $jobs, $threads thread(s) per worker, into $out"

# Slurm signals the batch shell only (--signal=B:TERM) two minutes before the time limit:
# forward it to eqbench, which marks its running cells incomplete for the resume and exits 143.
"$eqbench" run "$experiment" --out "$out" --shard "$task/$shards" --jobs "$jobs" "$@" &
run_pid=$!
interrupted=0
trap 'interrupted=1; kill -TERM "$run_pid" 2>/dev/null' TERM INT
status=0
wait "$run_pid" || status=$?
# A trapped signal ends a wait early: wait again until eqbench itself has exited.
while ((interrupted)); do
  interrupted=0 status=0
  wait "$run_pid" || status=$?
done
exit "$status"
