#!/usr/bin/env bash
# The stratified run (pipeline/config/strat, make RUN=strat all; issue 13,
# item 7) is the default run with its campaign drawn in KE strata: every
# config but campaign.conf is the default's (a link to it), and campaign.conf
# differs from the default's only in the strata and the count they add up
# to.  Its configs load (dustrim-campaign --print-make), and the strata are
# the design of the issue: 30 a decade from 1e-14 to 1e-8 J, 15 from 1e-8 to
# 1e-7 J, 90 below.
set -u
b=build/bin; s=pipeline/config/strat; d=pipeline/config/default
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
for f in $d/*.conf; do
  g=$s/$(basename "$f")
  [ "$(basename "$f")" = campaign.conf ] && continue
  check "strat/$(basename "$f") is the default's (a link to it)" \
    '[ -L "$g" ] && [ "$(readlink -f "$g")" = "$(readlink -f "$f")" ]'
done
check "strat has no config the default lacks" \
  '[ "$(cd $s && ls *.conf | sort)" = "$(cd $d && ls *.conf | sort)" ]'
# the keys = values of a campaign config, comments and blank lines dropped
kv() { sed -e 's/#.*//' -e 's/[[:space:]]*$//' -e '/^$/d' "$1"; }
dif=$(diff <(kv $d/campaign.conf) <(kv $s/campaign.conf) | grep '^[<>]' | sed 's/ = .*//' | sort -u | tr '\n' ' ')
check "campaign.conf differs only in collisions and the strata (got: $dif)" \
  '[ "$dif" = "< collisions > collisions > strata_counts > strata_ke " ]'
sum=$(kv $s/campaign.conf | sed -n 's/^strata_counts = //p' | tr ' ' '\n' | awk '{t += $1} END {print t}')
tot=$(kv $s/campaign.conf | sed -n 's/^collisions = //p')
check "the strata add up to the collisions ($sum = $tot)" '[ "$sum" = "$tot" ]'
check "the strata are the issue's design" \
  '[ "$(kv $s/campaign.conf | sed -n "s/^strata_ke = //p")" = "1e-20 1e-14 1e-13 1e-12 1e-11 1e-10 1e-9 1e-8 1e-7" ] &&
   [ "$(kv $s/campaign.conf | sed -n "s/^strata_counts = //p")" = "90 30 30 30 30 30 30 15" ]'
out=$($b/dustrim-campaign --config $s/collide.conf --campaign $s/campaign.conf --print-make 2>&1); rc=$?
check "the strat configs load, 8 shards (--print-make, exit $rc)" '[ $rc = 0 ] && [[ "$out" == *"NSHARDS := 8"* ]]'
echo "$out" | sed 's/^/# /'
exit $fail
