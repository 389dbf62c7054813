#!/usr/bin/env bash
# build/armsim-mpi (mpi/farm_mpi.c) under `mpirun -n 2 --oversubscribe` (and 3): sweep,
# batch, uncertainty and calibrate --loo byte-identical to build/armsim's serial runs; the
# farm alone (build/farm-mpi-test) in order on any number of ranks, with a worker's
# failure, a rank that ends early and a rank killed mid-run each ending the job with a
# clear error and no hang; a sweep whose rank 1 is killed mid-run, then --resume'd to
# the serial file; build/armsim linking no MPI, `make` alone needing no Open MPI.
# Usage: bash tests/mpi.sh [BUILD_DIR [PART]]   (default build; PART build, farm, commands
#        or kill: that part alone, as make mutate runs it)
set -u
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:-build}
only=${2:-}
want() { [ -z "$only" ] || [ "$only" = "$1" ]; }
case $build in /*) ;; *) build="$root/$build" ;; esac
armsim=$build/armsim
mpi=$build/armsim-mpi
farm=$build/farm-mpi-test
limit=${MPI_TIMEOUT:-300} # s per run: a hung job fails instead of stalling the suite
passed=0
failed=0
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# mpirun as CI runs it: as root (--allow-run-as-root), on a machine with fewer cores than
# ranks (--oversubscribe, --bind-to none), shared memory alone (no network), and no
# single-copy (CMA is refused in many containers)
export OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1
run_mpi=(mpirun --oversubscribe --bind-to none --mca btl self,vader)
[ "$(id -u)" -eq 0 ] && run_mpi+=(--allow-run-as-root)
# under the sanitizers Open MPI's own allocations are no leaks of ours
export ASAN_OPTIONS=${ASAN_OPTIONS:-}${ASAN_OPTIONS:+:}detect_leaks=0

ok() { passed=$((passed + 1)); echo "  ok   $1"; }
bad() {
  failed=$((failed + 1))
  echo "  FAIL $1"
  shift
  for m in "$@"; do echo "       $m"; done
}

# same NAME A B: files A and B byte-identical
same() {
  if cmp -s "$2" "$3"; then ok "$1"; else bad "$1" "$(cmp "$2" "$3" 2>&1 | head -1)"; fi
}

# mpi_run N OUT ERR ARGS...: mpirun -n N ARGS, stdout to OUT, stderr to ERR; its status
mpi_run() {
  local n=$1 out=$2 err=$3
  shift 3
  timeout "$limit" "${run_mpi[@]}" -n "$n" "$@" >"$out" 2>"$err"
}

cd "$scratch"
# the documents a command reads, at the paths the commands name them by
ln -s "$root/data" data

if want build; then
echo "mpi: build"
n=$(readelf -d "$armsim" | grep NEEDED | grep -c 'libmpi')
if [ "$n" -eq 0 ]; then ok "build/armsim links no MPI"; else bad "build/armsim links no MPI" "$(readelf -d "$armsim" | grep libmpi)"; fi
if readelf -d "$mpi" | grep NEEDED | grep -q 'libmpi'; then ok "build/armsim-mpi links MPI"; else bad "build/armsim-mpi links MPI"; fi
if bash "$root/tools/deps.sh" --list build | grep -q openmpi; then
  bad "make's packages (tools/deps.sh build) hold no Open MPI" "$(bash "$root/tools/deps.sh" --list build | grep openmpi)"
else ok "make's packages (tools/deps.sh build) hold no Open MPI"; fi
if bash "$root/tools/deps.sh" --list test | grep -q '^openmpi-bin$'; then ok "make test's packages hold Open MPI"; else bad "make test's packages hold Open MPI"; fi
# what `make` would do were mpi/farm_mpi.c new: nothing of MPI's
plan=$(make -C "$root" -n -W mpi/farm_mpi.c BUILD="$build" all 2>&1)
if grep -q 'farm_mpi\|mpicc\|armsim-mpi' <<<"$plan"; then
  bad "make alone builds nothing of MPI's" "$(grep -m1 'farm_mpi\|mpicc\|armsim-mpi' <<<"$plan")"
else ok "make alone builds nothing of MPI's"; fi

fi

if want farm; then
echo "mpi: the farm alone (build/farm-mpi-test)"
"$farm" --items 2000 >serial.txt 2>/dev/null
for n in 2 3; do
  if mpi_run "$n" farm.txt farm.err "$farm" --items 2000; then same "$n ranks: the serial order" serial.txt farm.txt
  else bad "$n ranks: the serial order" "exit $?: $(head -3 farm.err)"; fi
done
cat serial.txt serial.txt serial.txt >serial3.txt
if mpi_run 3 farm.txt farm.err "$farm" --items 2000 --runs 3; then same "3 ranks, 3 farms in a row" serial3.txt farm.txt
else bad "3 ranks, 3 farms in a row" "$(head -3 farm.err)"; fi
seq 1 700 >lines.txt
"$farm" --stdin <lines.txt >serial_in.txt 2>/dev/null
if timeout "$limit" "${run_mpi[@]}" -n 2 "$farm" --stdin <lines.txt >farm.txt 2>farm.err; then
  same "2 ranks: items from stdin" serial_in.txt farm.txt
else bad "2 ranks: items from stdin" "$(head -3 farm.err)"; fi
head -1234 serial.txt >prefix.txt
# one rank: the thread farm keeps the same promise, also when the failure (at once)
# overtakes a slower item before it on the other thread
for fail in 1 1234; do
  head -"$fail" serial.txt >prefix1.txt
  "$farm" --items 2000 --fail "$fail" >farm.txt 2>farm.err
  rc=$?
  if [ "$rc" -ne 0 ] && grep -q "item $fail failed on purpose" farm.err && cmp -s prefix1.txt farm.txt; then
    ok "one rank (threads): item $fail's failure: exit $rc, its reason, every item before it"
  else bad "one rank (threads): item $fail's failure: exit $rc, its reason, every item before it" "$(head -2 farm.err)" "$(wc -l <farm.txt) lines"; fi
done
mpi_run 3 farm.txt farm.err "$farm" --items 2000 --fail 1234
rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q 'item 1234 failed on purpose' farm.err && cmp -s prefix.txt farm.txt; then
  ok "a worker's failure: exit $rc, its reason, every item before it"
else bad "a worker's failure: exit $rc, its reason, every item before it" "$(head -2 farm.err)" "$(wc -l <farm.txt) lines"; fi
# a failure on rank 0's own worker, at the first item >= 1000 it takes (which, the
# farm decides): the items before that one, all of them, then the error
mpi_run 2 farm.txt farm.err "$farm" --items 2000 --fail-rank0 1000
rc=$?
j=$(sed -n 's/.*item \([0-9]*\) failed on purpose.*/\1/p' farm.err | head -1)
head -"${j:-0}" serial.txt >prefix.txt
if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && [ -n "$j" ] && [ "$j" -ge 1000 ] && cmp -s prefix.txt farm.txt; then
  ok "a failure on rank 0's worker (item $j): exit $rc, every item before it, no more"
else bad "a failure on rank 0's worker: exit $rc, every item before it, no more" "$(head -2 farm.err)" "$(wc -l <farm.txt) lines, item '$j'"; fi
mpi_run 3 farm.txt farm.err "$farm" --items 2000 --leave 2
rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q 'rank 2 ended its command.*rank 2: no data here' farm.err; then
  ok "a rank that ends early: exit $rc, named, its error"
else bad "a rank that ends early: exit $rc, named, its error" "$(head -2 farm.err)"; fi
mpi_run 2 farm.txt farm.err "$farm" --items 4000 --die 1500
rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q 'rank 1' farm.err && [ "$(wc -l <farm.txt)" -lt 4000 ]; then
  ok "a rank killed mid-run: exit $rc, rank 1 named, no hang"
else bad "a rank killed mid-run: exit $rc, rank 1 named, no hang" "$(grep -v '^-*$' farm.err | head -3)"; fi

fi

if want commands; then
echo "mpi: the commands, 2 ranks against build/armsim"
# cmd NAME OUTFILTER ARGS...: build/armsim ARGS vs armsim-mpi on one rank (no mpirun)
# and on 2 ranks, stdout byte-identical (OUTFILTER: a sed script for what differs by
# nature, such as a wall time)
cmd() {
  local name=$1 filter=$2
  shift 2
  "$armsim" "$@" <"${STDIN:-/dev/null}" 2>serial.err | sed "$filter" >serial.out
  local rc=${PIPESTATUS[0]}
  if [ "$rc" -ne 0 ]; then bad "$name: build/armsim" "exit $rc: $(head -2 serial.err)"; return; fi
  "$mpi" "$@" <"${STDIN:-/dev/null}" 2>one.err | sed "$filter" >one.out
  if [ "${PIPESTATUS[0]}" -eq 0 ]; then same "$name: armsim-mpi, one rank" serial.out one.out
  else bad "$name: armsim-mpi, one rank" "$(head -2 one.err)"; fi
  timeout "$limit" "${run_mpi[@]}" -n 2 "$mpi" "$@" <"${STDIN:-/dev/null}" 2>two.err | sed "$filter" >two.out
  rc=${PIPESTATUS[0]}
  if [ "$rc" -eq 0 ]; then same "$name: mpirun -n 2" serial.out two.out
  else bad "$name: mpirun -n 2" "exit $rc: $(grep -v '^-*$' two.err | head -2)"; fi
}
cmd "sweep, planar --grid 9" '' sweep --grid 9
cmd "sweep, octarm --grid 2 (json)" '' sweep --arm octarm --grid 2 --format json
"$armsim" sweep --arm octarm --grid 2 --out serial.csv 2>/dev/null
if mpi_run 2 two.out two.err "$mpi" sweep --arm octarm --grid 2 --out two.csv && [ -s two.csv ] && [ ! -s two.out ]; then
  same "sweep --out FILE.csv: 2 ranks, one file" serial.csv two.csv
else bad "sweep --out FILE.csv: 2 ranks, one file" "$(grep -v '^-*$' two.err | head -2)"; fi
if [ -z "$(ls ./*.part 2>/dev/null)" ]; then ok "no .part left"; else bad "no .part left" "$(ls ./*.part)"; fi
# batch: jobs on stdin, one JSON line each out; wall_s (last) differs by nature
cat >jobs.jsonl <<'EOF'
{"id":1,"command":"equilibrium","pressures":[150,200]}
{"id":2,"command":"simulate","t_end":0.2,"pressures":[200,120]}
{"id":3,"command":"equilibrium","arm":"octarm","pressures":[150,150,120,150,150,120,150,150,120]}
{"id":4,"command":"nonsense"}

{"id":5,"command":"inverse","tip":[0.1,0,0.3]}
{"id":6,"command":"equilibrium","p1":120,"p2":181}
EOF
STDIN=jobs.jsonl cmd "batch, 7 lines on stdin" 's/,"wall_s":[-0-9.e+]*//' batch --threads 2
cmd "batch --jobs FILE" 's/,"wall_s":[-0-9.e+]*//' batch --jobs jobs.jsonl
cmd "uncertainty (json)" '' uncertainty --samples 24 --grid 3 --seed 7 --format json
cmd "uncertainty (csv)" '' uncertainty --samples 24 --grid 3 --seed 7 --format csv
cmd "calibrate --loo" '' calibrate --loo

fi

if want kill; then
echo "mpi: a rank killed mid-sweep, then --resume"
# four modules a section: a few seconds on 2 ranks, so that the kill comes well before
# the end on a quick machine (a kill that misses fails the test, not the code)
args=(sweep --arm octarm --grid 3 --modules 4)
"$armsim" "${args[@]}" --out serial.csv 2>/dev/null
rm -f map.csv map.csv.part
timeout "$limit" "${run_mpi[@]}" -n 2 "$mpi" "${args[@]}" --out map.csv >kill.out 2>kill.err &
job=$!
victim=
for _ in $(seq 1 600); do # up to 60 s: rows streamed, and rank 1 found
  if [ -z "$victim" ]; then
    for p in $(pgrep -P "$job" 2>/dev/null; pgrep -P "$(pgrep -P "$job" | head -1)" 2>/dev/null); do
      if tr '\0' '\n' <"/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then victim=$p; fi
    done
  fi
  [ -n "$victim" ] && [ "$(cat map.csv.part 2>/dev/null | wc -l)" -gt 50 ] && break
  sleep 0.1
done
[ -n "$victim" ] && kill -9 "$victim"
wait "$job"
rc=$?
rows=$(cat map.csv.part 2>/dev/null | wc -l)
all=$(wc -l <serial.csv)
if [ -n "$victim" ] && [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] && grep -q 'rank 1' kill.err && [ ! -e map.csv ] &&
   [ "$rows" -gt 1 ] && [ "$rows" -lt "$all" ]; then
  ok "rank 1 killed: exit $rc, rank 1 named, map.csv.part holds $rows of $all lines, no map.csv"
else
  bad "rank 1 killed: exit $rc, rank 1 named, map.csv.part holds some lines, no map.csv" \
    "victim '${victim}', $rows of $all lines, map.csv $([ -e map.csv ] && echo present || echo absent)" \
    "$(grep -v '^-*$' kill.err | head -3)"
fi
# the same interrupted file resumed on one rank (no mpirun) and under mpirun -n 2
mkdir -p one two
cp map.csv.part one/ 2>/dev/null
cp map.csv.part two/ 2>/dev/null
if (cd one && "$mpi" "${args[@]}" --out map.csv --resume >../resume.out 2>../resume.err) && [ ! -e one/map.csv.part ]; then
  same "--resume on one rank: the serial file" serial.csv one/map.csv
else bad "--resume on one rank: the serial file" "$(head -2 resume.err)"; fi
if (cd two && mpi_run 2 ../resume.out ../resume.err "$mpi" "${args[@]}" --out map.csv --resume) && [ ! -e two/map.csv.part ]; then
  same "--resume under mpirun -n 2: the serial file" serial.csv two/map.csv
else bad "--resume under mpirun -n 2: the serial file" "$(grep -v '^-*$' resume.err | head -2)"; fi
fi

echo "mpi: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
