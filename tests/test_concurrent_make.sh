#!/usr/bin/env bash
# Two makes on one run (issue 16): they must not run one stage twice side by
# side, nor leave a half-written or zero-filled output that the next make
# calls up to date.  The test holds the pile stage's lock
# (pipeline/stage.sh) while it starts two makes of the same target, so that
# both are surely inside the stage at once; then it lets go.  Exactly one
# of them runs dustrim-pile, the other waits and then skips the stage (its
# inputs are recorded as unchanged); both exit 0; the outputs equal a direct
# run's byte for byte, and no temporary or lock file of the programs is left.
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

mk() { make --no-print-directory RUN=smoke CONF="$T/conf" DATA="$T/data" FIG="$T/fig" \
         "$T/data/piles.h5" > "$T/make$1.log" 2>&1; echo $? > "$T/make$1.rc"; }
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
exit $fail
