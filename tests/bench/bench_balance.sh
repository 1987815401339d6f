#!/usr/bin/env bash
# Shard balance (issue 17): a run's collide stage with the interleaved split
# and with the cost-balanced plan, make -jJOBS (default 2), in scratch
# folders.  Prints, for each: the stage's wall time (shards only: libraries
# and plan are made first), the summed CPU of its collisions (cpu_s), the
# ratio wall / (CPU / JOBS) (1 is perfect; it also counts each shard's
# start-up, which the smoke run's 10 ms collisions make large), and the
# costliest shard's CPU over the mean shard's (the balance itself).
#   bash tests/bench/bench_balance.sh [RUN] [JOBS]      (RUN default smoke)
set -eu
cd "$(dirname "$0")/../.."
run=${1:-smoke}; jobs=${2:-2}
T=$(mktemp -d /tmp/dustrim-balance.XXXXXX)
trap 'rm -rf "$T"' EXIT
make -s programs
cpus() { for f in "$1"/collisions/shard-*.h5; do
  h5dump -w 0 -d /collisions/cpu_s "$f" | sed -n 's/^ *([0-9]*): \([-+0-9.e, ]*\)$/\1/p' \
    | tr ',' '\n' | awk '{s += $1} END {printf "%.6f\n", s}'; done; }
for bal in interleave cost; do
  cp -r "pipeline/config/$run" "$T/conf-$bal"
  sed -i "s/^\[campaign\]$/[campaign]\nbalance = $bal/" "$T/conf-$bal/campaign.conf"
  M=(make -s --no-print-directory RUN="$run" CONF="$T/conf-$bal" DATA="$T/$bal" FIG="$T/fig" PAPER_DIR="$T/paper")
  "${M[@]}" "$T/$bal/collisions/plan.txt" > /dev/null 2>&1
  t0=$(date +%s.%N)
  "${M[@]}" -j"$jobs" collide > "$T/$bal.log" 2>&1
  t1=$(date +%s.%N)
  cpus "$T/$bal" > "$T/$bal.cpu"
  awk -v bal="$bal" -v w="$(echo "$t1 - $t0" | bc -l)" -v j="$jobs" '
    {s += $1; if ($1 > m) m = $1; n++}
    END {printf "%-10s wall %7.2f s  CPU %7.2f s  wall/(CPU/%d) %5.2f  costliest/mean shard %5.3f (%d shards)\n",
         bal, w, s, j, w / (s / j), m / (s / n), n}' "$T/$bal.cpu"
done
