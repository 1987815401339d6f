#!/usr/bin/env bash
# The default run tests every claim (issue 13, item 7): its campaign is drawn
# in KE strata with at least 30 collisions in every decade from 1e-14 to
# 1e-8 J and at least 15 from 1e-8 to 1e-7 J, at least 10 above 2e-8 J (the
# CrushHeight claim's range, claims.min_n of stats.conf), and the strata add
# up to campaign.collisions.  A guard against thinning the design to save
# time; and the configs load (dustrim-campaign --print-make).
set -u
b=build/bin; d=pipeline/config/default
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
kv() { sed -e 's/#.*//' -e 's/[[:space:]]*$//' -e '/^$/d' "$1"; }
edges=$(kv $d/campaign.conf | sed -n 's/^strata_ke = //p')
counts=$(kv $d/campaign.conf | sed -n 's/^strata_counts = //p')
tot=$(kv $d/campaign.conf | sed -n 's/^collisions = //p')
minn=$(kv $d/stats.conf | sed -n 's/^min_n = //p')
echo "# strata_ke = $edges; strata_counts = $counts; collisions = $tot; claims.min_n = ${minn:-?}"
# collisions of the strata that lie inside [lo, hi]
inside() {
  awk -v e="$edges" -v c="$counts" -v lo="$1" -v hi="$2" 'BEGIN {
    ne = split(e, E, " "); nc = split(c, C, " "); t = 0
    if (ne != nc + 1) { print -1; exit }
    for (i = 1; i <= nc; i++) if (E[i] >= lo * (1 - 1e-9) && E[i + 1] <= hi * (1 + 1e-9)) t += C[i]
    print t }'
}
check "the default campaign is stratified" '[ -n "$edges" ] && [ -n "$counts" ]'
check "one count per stratum" '[ "$(inside 0 1)" != -1 ]'
for dec in -14 -13 -12 -11 -10 -9; do
  lo=1e$dec; hi=1e$((dec + 1)); k=$(inside $lo $hi)
  check "at least 30 collisions in $lo..$hi J ($k)" '[ "$k" -ge 30 ]'
done
k=$(inside 1e-8 1e-7)
check "at least 15 collisions in 1e-8..1e-7 J ($k)" '[ "$k" -ge 15 ]'
k=$(inside 2e-8 1)
check "at least claims.min_n (${minn:-10}) collisions above 2e-8 J ($k)" '[ "$k" -ge "${minn:-10}" ]'
sum=$(echo "$counts" | tr ' ' '\n' | awk '{t += $1} END {print t}')
check "the strata add up to the collisions ($sum = $tot)" '[ "$sum" = "$tot" ]'
out=$($b/dustrim-campaign --config $d/collide.conf --campaign $d/campaign.conf --print-make 2>&1); rc=$?
check "the default configs load (--print-make, exit $rc)" '[ $rc = 0 ] && [[ "$out" == *"NSHARDS := "* ]]'
exit $fail
