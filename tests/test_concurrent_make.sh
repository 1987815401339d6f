#!/usr/bin/env bash
# Two makes on one run (issue 16): they must not run one stage twice side by
# side, nor leave a half-written or zero-filled output that the next make
# calls up to date.  Two locks see to it, and each is tested alone.
#  1. The stage lock (pipeline/stage.sh; the run lock bypassed through
#     DUSTRIM_RUN_LOCK): the test holds the pile stage's lock while it starts
#     two makes of the same target, so that both are surely inside the stage
#     at once; then it lets go.  Exactly one of them runs dustrim-pile, the
#     other waits and then skips the stage (its inputs are recorded as
#     unchanged); both exit 0; the outputs equal a direct run's byte for
#     byte, and no temporary or lock file of the programs is left.
#  2. The run folder's lock (pipeline/runlock.sh, $(DATA)/.make.lock): the
#     test holds it while two makes of a figure (a rule that writes under its
#     own name, outside any stage lock) start; both wait, with a note; let
#     go, one make draws the figure and the other finds it up to date.  A
#     make holds the lock while it runs and lets go when it ends.
set -u
cd "$(dirname "$0")/.."
T=$(mktemp -d /tmp/dustrim-cmake.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0; fail=0
check() { n=$((n+1)); if eval "$2"; then echo "ok $n - $1"; else echo "not ok $n - $1"; fail=1; fi; }

mkdir -p "$T/conf" "$T/data/tables" "$T/direct"
cp tests/data/small-piles.conf "$T/conf/pile.conf"
git=$(git describe --always --dirty 2>/dev/null || echo unknown)
DUSTRIM_GIT=$git build/bin/dustrim-pile --config "$T/conf/pile.conf" -o "$T/direct/piles.h5" \
  --table "$T/direct/piles.dat" 2> /dev/null
check "the direct reference run works" '[ -s "$T/direct/piles.h5" ]'

mk() { DUSTRIM_RUN_LOCK="$T/data" make --no-print-directory RUN=smoke CONF="$T/conf" DATA="$T/data" \
         FIG="$T/fig" "$T/data/piles.h5" > "$T/make$1.log" 2>&1; echo $? > "$T/make$1.rc"; }
lock="$T/data/.piles.h5.stage.lock"
exec 8>>"$lock"
flock 8
mk 1 & p1=$!
mk 2 & p2=$!
# Wait until both makes are inside stage.sh, waiting on the lock.
for _ in $(seq 1 300); do
  [ "$(grep -l 'another make is running this stage' "$T"/make?.log 2>/dev/null | wc -l)" = 2 ] && break
  sleep 0.1
done
check "both makes reached the stage and wait for its lock" \
  '[ "$(grep -l "another make is running this stage" "$T"/make?.log | wc -l)" = 2 ]'
flock -u 8
exec 8>&-
wait $p1 $p2
check "both makes exit 0" '[ "$(cat "$T/make1.rc")" = 0 ] && [ "$(cat "$T/make2.rc")" = 0 ]'
ran=$(cat "$T"/make?.log | grep -c 'dustrim-pile: 3 piles')
skipped=$(cat "$T"/make?.log | grep -c 'inputs unchanged in content, not rerun')
check "the program ran once ($ran), the other make skipped the stage ($skipped)" \
  '[ "$ran" = 1 ] && [ "$skipped" = 1 ]'
check "the outputs equal the direct run byte for byte" \
  'cmp -s "$T/data/piles.h5" "$T/direct/piles.h5" && cmp -s "$T/data/tables/piles.dat" "$T/direct/piles.dat"'
check "no temporary or program lock file is left" \
  '[ -z "$(find "$T/data" -name "*.tmp*" -o -name "*.lock" ! -name "*.stage.lock")" ]'
mk 3
check "a third make finds the target up to date" \
  '[ "$(cat "$T/make3.rc")" = 0 ] && ! grep -q "dustrim-pile --config" "$T/make3.log"'

# 2. the run folder's lock
fig() { make --no-print-directory RUN=smoke CONF="$T/conf" DATA="$T/data" FIG="$T/fig" \
          "$T/fig/pile-library.png" > "$T/fig$1.log" 2>&1; echo $? > "$T/fig$1.rc"; }
runlock="$T/data/.make.lock"
exec 7>>"$runlock"
flock 7
fig 1 & f1=$!
fig 2 & f2=$!
for _ in $(seq 1 300); do
  [ "$(grep -l 'another make is running on this run folder' "$T"/fig?.log 2>/dev/null | wc -l)" = 2 ] && break
  sleep 0.1
done
check "both makes wait for the run folder's lock, with a note naming it" \
  '[ "$(grep -l "another make is running on this run folder (lock $runlock)" "$T"/fig?.log | wc -l)" = 2 ] &&
   [ ! -e "$T/fig/pile-library.png" ]'
flock -u 7
exec 7>&-
wait $f1 $f2
drew=$(cat "$T"/fig?.log | grep -c "gnuplot -e")
check "both exit 0; the figure was drawn by one make only (gnuplot ran $drew times: png and pdf)" \
  '[ "$(cat "$T/fig1.rc")" = 0 ] && [ "$(cat "$T/fig2.rc")" = 0 ] && [ "$drew" = 2 ] &&
   [ "$(grep -l "gnuplot -e" "$T"/fig?.log | wc -l)" = 1 ] && grep -q "is up to date" "$T"/fig?.log'
check "the figure is whole" 'pipeline/figcheck.sh "$T/fig/pile-library.png" "$T/fig/pile-library.pdf"'
# while a make runs it holds the lock; after it ends, the lock is free again
echo "# changed: the pile stage and the figure run again" >> "$T/conf/pile.conf"
fig 3 & f3=$!
held=0
for _ in $(seq 1 100); do
  if ! flock -n "$runlock" true; then held=1; break; fi
  kill -0 $f3 2> /dev/null || break
  sleep 0.02
done
wait $f3
sleep 0.3
check "a running make holds the run folder's lock ($held) and lets go when it ends" \
  '[ $held = 1 ] && [ "$(cat "$T/fig3.rc")" = 0 ] && flock -n "$runlock" true'
# shard makes (the Slurm array: one make per shard on one folder) share it
exec 7>>"$runlock"
flock -s 7
sleep 4 & sp=$!  # stands for the make: its holder lets go when it ends
timeout 5 pipeline/runlock.sh "$T/data" $sp shared; rc_s=$?
timeout 3 pipeline/runlock.sh "$T/data" $sp exclusive 2> "$T/rl.err"; rc_x=$?
flock -u 7
exec 7>&-
wait $sp; sleep 0.3
check "the lock shared: another shared holder goes on ($rc_s), an exclusive one waits ($rc_x, with a note)" \
  '[ $rc_s = 0 ] && [ $rc_x = 124 ] && grep -q "another make is running on this run folder" "$T/rl.err"'
check "make -n takes no lock (a dry run while the lock is held)" \
  'timeout 30 flock "$runlock" make --no-print-directory -n RUN=smoke CONF="$T/conf" DATA="$T/data" FIG="$T/fig" \
     "$T/fig/pile-library.png" > /dev/null 2>&1'
exit $fail
