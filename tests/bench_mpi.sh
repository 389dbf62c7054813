#!/usr/bin/env bash
# make bench's MPI rows: `armsim-mpi sweep` of Octarm VI on 1 and 2 ranks (steady states
# per second, the parallel efficiency), then the 6-values-per-pressure map (6^9 =
# 10,077,696 steady states) on 64 and 1,024 ranks extrapolated from what was measured,
# the assumptions printed. A benchmark, not a test: it prints, it does not judge.
# Usage: bash tests/bench_mpi.sh [BUILD_DIR]   (default build)
#        BENCH_MPI_GRID (default 3: 3^9 = 19683 states), BENCH_MPI_REPS (default 3: the
#        best of each is kept), BENCH_MPI_NICE (default 10: as root, the runs at nice -10)
set -eu
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:-build}
case $build in /*) ;; *) build="$root/$build" ;; esac
mpi=$build/armsim-mpi
grid=${BENCH_MPI_GRID:-3}
reps=${BENCH_MPI_REPS:-3}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

export OMPI_MCA_btl_vader_single_copy_mechanism=none
run_mpi=(mpirun --oversubscribe --bind-to none --mca btl self,vader)
[ "$(id -u)" -eq 0 ] && run_mpi+=(--allow-run-as-root)
# the cores as a cluster's are, the job's own: as root the timed runs go at nice -10
# (BENCH_MPI_NICE=N: -N; 0: as they come), so that what else runs here yields to them
prio=()
nice_n=${BENCH_MPI_NICE:-10}
if [ "$(id -u)" -eq 0 ] && [ "$nice_n" != 0 ]; then prio=(nice -n "-$nice_n"); fi

now() { date +%s.%N; }
# the wall time of a command, s (date +%s.%N)
timed() {
  local t0 t1
  t0=$(now)
  "${prio[@]}" "$@" >/dev/null 2>>"$scratch/stderr"
  t1=$(now)
  awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }'
}
min() { awk -v a="$1" -v b="$2" 'BEGIN { print (a < b ? a : b) }'; }

states=$(awk -v g="$grid" 'BEGIN { printf "%d", g ^ 9 }')
sweep=(sweep --arm octarm --grid "$grid")
echo "== many machines: armsim-mpi sweep, Octarm VI, $grid^9 = $states steady states, CSV to --out (best of $reps;"
echo "   mpirun -n K --bind-to none on this machine's $(nproc) cores${prio[*]:+ at ${prio[*]}}; one worker a rank, rank 0 working too)"

# the launch alone (MPI_Init, the model built, MPI_Finalize): a 4-state planar sweep
s1=1e9 s2=1e9 t1=1e9 t2=1e9
for _ in $(seq 1 "$reps"); do
  s1=$(min "$s1" "$(timed "${run_mpi[@]}" -n 1 "$mpi" sweep --grid 2)")
  s2=$(min "$s2" "$(timed "${run_mpi[@]}" -n 2 "$mpi" sweep --grid 2)")
done
for _ in $(seq 1 "$reps"); do # interleaved: the machine's other load falls on both alike
  t1=$(min "$t1" "$(timed "${run_mpi[@]}" -n 1 "$mpi" "${sweep[@]}" --threads 1 --out "$scratch/one.csv")")
  t2=$(min "$t2" "$(timed env ARMSIM_MPI_STATS=1 "${run_mpi[@]}" -n 2 "$mpi" "${sweep[@]}" --out "$scratch/two.csv")")
done
same=$(cmp -s "$scratch/one.csv" "$scratch/two.csv" && echo "byte-identical" || echo "DIFFERENT")
# rank 0's own costs on 2 ranks, from the last run's ARMSIM_MPI_STATS line
stats=$(grep 'armsim-mpi: farm:' "$scratch/stderr" | tail -1)
emit_s=$(sed -n 's/.*emit \([0-9.]*\) s.*/\1/p' <<<"$stats")
coord_us=$(sed -n 's/.*(\([0-9.]*\) us a chunk).*/\1/p' <<<"$stats")
chunks=$(sed -n 's/.* \([0-9]*\) chunks to the others.*/\1/p' <<<"$stats")
items=$(sed -n 's/.*farm: \([0-9]*\) items.*/\1/p' <<<"$stats")
util=$(sed -n 's/.*in work() \([0-9.]*\)% of the farm.*/\1/p' <<<"$stats")

awk -v N="$states" -v T1="$t1" -v T2="$t2" -v S1="$s1" -v S2="$s2" -v emit="${emit_s:-0}" -v load="$(cut -d' ' -f1 /proc/loadavg)" \
    -v coord="${coord_us:-0}" -v ncores="$(nproc)" -v util="${util:-0}" -v chunks="${chunks:-0}" -v items="${items:-1}" -v same="$same" -v grid="$grid" '
BEGIN {
  t1 = T1; t2 = T2; s1 = S1; s2 = S2
  r1 = N / (t1 - s1); r2 = N / (t2 - s2); weff = r2 / (2 * r1)
  printf "sweep   launch alone (mpirun, MPI_Init, a 4-state sweep)     1 rank %5.2f s, 2 ranks %5.2f s\n", s1, s2
  printf "sweep   1 rank   %8.0f states/s  (%.2f s wall, the launch taken off)\n", r1, t1
  printf "sweep   2 ranks  %8.0f states/s  (%.2f s wall, the launch taken off); output %s to 1 rank'\''s\n", r2, t2, same
  printf "sweep   parallel efficiency, 2 ranks: %.0f%% of wall time (rate2 / (2 rate1); target 85%%), with the launch %.0f%%\n",
         100 * weff, 100 * (N / t2) / (2 * N / t1)
  printf "sweep   the workers in work() %.1f%% of the 2-rank farm'\''s time (ARMSIM_MPI_STATS): the farm'\''s own efficiency;\n", util
  printf "        the wall figure is the farm'\''s only on an idle machine (load average %s on %d cores: the work itself\n", load, ncores
  printf "        runs slower when other processes share the cores)\n"
  eff = util / 100
  erow = emit / N                 # rank 0 writing one CSV row, s
  cpc = coord * 1e-6              # rank 0 handing out and taking back one chunk, s (its polling included)
  # the 6^9 map: chunks of 60 points (10 lines of 6, arm_sweep_chunk_points), about 20 ms
  # of work a message (mpi/farm_mpi.c)
  M = 6 ^ 9; B = 60; titem = B / r1; per = int(0.02 / titem); if (per < 1) per = 1
  msgs = M / B / per
  printf "== the 6^9 = %d-state Octarm VI map, extrapolated from the rates above\n", M
  printf "   assumptions: every rank a core of its own, as fast as this machine'\''s 1-rank rate (%.0f states/s),\n", r1
  printf "   times the share of the time the 2-rank farm kept its workers in work() (%.0f%%: the chunks are\n", 100 * eff
  printf "   independent, each from rest, so nothing else grows with the ranks);\n"
  printf "   rank 0 writes every row (%.2f us a row, measured) and hands out %d messages of %d items of %d points\n", 1e6 * erow, msgs, per, B
  printf "   (%.0f us of its main thread each, measured: the turns of its loop that moved something); the two\n", 1e6 * cpc
  printf "   overlap: the run takes the longer of the work spread over the ranks and rank 0'\''s serial share; the launch,\n"
  printf "   the network (shared memory here) and a file system slower than this disk are not counted\n"
  split("64 1024", K, " ")
  for (k = 1; k <= 2; k++) {
    work = M / (K[k] * r1 * eff); serial = M * erow + msgs * cpc
    t = work > serial ? work : serial
    bound = (work > serial) ? "the ranks bound it" : "rank 0 bounds it"
    printf "sweep   %4d ranks  %8.1f s  (%.1f min; the work %.1f s, rank 0'\''s share %.1f s: %s)\n", K[k], t, t / 60, work, serial, bound
  }
  printf "sweep   for scale: 1 rank %.1f h\n", M / r1 / 3600
}'
load=$(cut -d' ' -f1 /proc/loadavg)
echo "load average over the last minute: $load"
