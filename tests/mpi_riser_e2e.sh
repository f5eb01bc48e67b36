#!/usr/bin/env bash
# `mpiexec -n NP riser …` writes what one process writes (issue 16, part 4): the same state hash
# in summary.json and byte-identical result files and ParaView frames (summary.json compared
# without its wall-clock timings). Usage: mpi_riser_e2e.sh RISER MPIEXEC NP WORKDIR [mpiexec flags]
set -euo pipefail
riser=$1 mpiexec=$2 np=$3 work=$4
shift 4
rm -rf "$work"
mkdir -p "$work"
args=(--end-time 0.3 --particles 3000 --inlet-velocity 6.5 --feed-layer 3 --threads 1
      --write-every 0.15 -q)
"$riser" "${args[@]}" --output "$work/one"
"$mpiexec" -n "$np" "$@" "$riser" "${args[@]}" --output "$work/many"
fail=0
h1=$(grep '"state_hash"' "$work/one/summary.json")
h2=$(grep '"state_hash"' "$work/many/summary.json")
echo "one process: $h1"
echo "$np ranks:    $h2"
[ "$h1" = "$h2" ] || { echo "FAIL: the state hashes differ"; fail=1; }
for f in orientation.csv orientation_series.csv exit_time.csv gas_profiles.csv particles.pvd \
         gas.pvd particles/particles_00000150.vtp particles/particles_00000300.vtp \
         gas/gas_00000300.vtr; do
  cmp -s "$work/one/$f" "$work/many/$f" || { echo "FAIL: $f differs"; fail=1; }
done
diff <(grep -v -E 'wall_time_s|wall_seconds_per' "$work/one/summary.json") \
     <(grep -v -E 'wall_time_s|wall_seconds_per' "$work/many/summary.json") ||
  { echo "FAIL: summary.json differs beyond its timings"; fail=1; }
# bad input is refused on every rank with exit 2 and no output directory
set +e
"$mpiexec" -n "$np" "$@" "$riser" --particles -5 --output "$work/bad" -q 2> "$work/bad.err"
rc=$?
set -e
[ "$rc" -ne 0 ] || { echo "FAIL: --particles -5 accepted under mpiexec"; fail=1; }
grep -q "particles" "$work/bad.err" || { echo "FAIL: the refusal does not name the key"; fail=1; }
[ ! -e "$work/bad" ] && [ ! -e "$work/bad.partial" ] || { echo "FAIL: output left by bad input"; fail=1; }
[ $fail -eq 0 ] && echo "ok: $np ranks wrote what one process writes"
exit $fail
