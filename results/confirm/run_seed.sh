#!/usr/bin/env bash
# One confirmation run and its evaluations (docs/PROTOCOL.md), from the frozen checkout.
# usage: run_seed.sh CORE MISSION METHOD_DIR SEED  (METHOD_DIR: preset or curriculum-off)
set -euo pipefail
core=$1 mission=$2 kind=$3 seed=$4
export XLA_FLAGS="--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1" OMP_NUM_THREADS=1
run="results/confirm/$mission/$kind/seed$seed"
case "$kind" in
  preset) method=(--method sesac-plus6) ;;
  curriculum-off)
    method=(--method sac-pc --tau 5e-3 --relabel True --critic-lr 3e-4 --replay-capacity 600000
            --updates-per-step 2 --actor-average 0.1)
    if [ "$mission" = mtcm ]; then
      method+=(--mirror 0.5 --q-target-max 12000 --no-mtcm-success-ends --max-time-s 120)
    fi ;;
  *) echo "unknown kind $kind" >&2; exit 2 ;;
esac
t() { taskset -c "$core" nice -n 5 "$@"; }
t sesac train --mission "$mission" "${method[@]}" --seed "$seed" --episodes 3000 --no-progress --out "$run"
t sesac evaluate "$run" --episodes 20
t sesac evaluate "$run" --suite randomized --episodes 100
t sesac evaluate "$run" --suite wind --episodes 100
if [ "$mission" = mtcm ]; then
  t sesac evaluate "$run" --suite randomized --episodes 100 --fly-on 30
fi
