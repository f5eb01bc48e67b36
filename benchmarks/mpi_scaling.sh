#!/usr/bin/env bash
# Strong and weak scaling of the riser over MPI ranks (issue 16, part 5): wall seconds per
# simulated second (summary.json's wall_seconds_per_simulated_second, which excludes nothing but
# the program's start) for 1 and 2 ranks of one thread each on 10 × 10 × 60 gas cells.
#   benchmarks/mpi_scaling.sh [RISER] [END_TIME]
# Cases: "spread" (6.5 m/s, the cylinders fed over the whole height: every slab holds its share)
# and "bed" (5 m/s, fed at the base as in the paper: the bed lies in the lowest slab's layers).
set -euo pipefail
riser=${1:-build/release/examples/riser}
T=${2:-0.2}
export OMPI_MCA_mpi_yield_when_idle=1 OMP_WAIT_POLICY=passive
[ "$(id -u)" -eq 0 ] && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { # name np particles case
  local name=$1 np=$2 n=$3 kind=$4 extra
  if [ "$kind" = spread ]; then extra=(--inlet-velocity 6.5 --feed-layer 3); else extra=(--inlet-velocity 5); fi
  local args=(--grid 10,10,60 --particles "$n" --end-time "$T" --threads 1 --write-every 0 -q
              "${extra[@]}" --output "$work/$name")
  if [ "$np" -eq 1 ]; then "$riser" "${args[@]}"; else mpirun -np "$np" --oversubscribe "$riser" "${args[@]}"; fi
  local w h
  w=$(grep -o '"wall_seconds_per_simulated_second": [0-9.e+-]*' "$work/$name/summary.json" | awk '{print $2}')
  h=$(grep -o '"state_hash": "[0-9a-f]*"' "$work/$name/summary.json" | awk '{print $2}')
  printf '%-8s %2d rank(s) %6d cylinders  %8.2f wall s per simulated s  %s\n' "$kind" "$np" "$n" "$w" "$h"
}
for kind in spread bed; do
  for n in 20000 50000; do
    run "$kind-$n-1" 1 "$n" "$kind"
    run "$kind-$n-2" 2 "$n" "$kind"
  done
  run "$kind-weak-1" 1 10000 "$kind"   # weak: 10 000 cylinders per rank
done
