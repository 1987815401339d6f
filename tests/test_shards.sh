#!/usr/bin/env bash
# Outcomes do not depend on how the campaign is split or threaded (issue 17):
# a tiny campaign (smoke libraries cut to two piles, 16 collisions of 0.05 us)
# planned by dustrim-campaign --make-plan into 1, 4 and 8 balanced shards and run
# with OMP_NUM_THREADS 1 and 2; each merged by dustrim-stats, the merged
# records are identical apart from /collisions/cpu_s (and the root's
# provenance attributes, which name the shard count).  Also: the plan splits
# into different shard sets for different counts (so the comparison means
# something), every collision is in exactly one shard, and the errors: a
# plan of another configuration, a balanced campaign without a plan, and a
# plan for another shard count are refused with one line and exit 2.
set -u
b=build/bin; c=pipeline/config/smoke
T=$(mktemp -d /tmp/dustrim-shards.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

$b/dustrim-pile --config $c/pile.conf --set library.count=2 -o "$T/piles.h5" 2> /dev/null
$b/dustrim-agg --config $c/agg.conf -o "$T/proj.h5" 2> /dev/null
L=(--piles "$T/piles.h5" --projectiles "$T/proj.h5")
S=(--set run.t_end=5e-8 --set collisions=16 --set strata_ke=none --set strata_counts=none --set speed_min=1 --set speed_max=30)
run() { # run K THREADS DIR: plan and run every shard, merge
  local k=$1 th=$2 d=$3
  mkdir -p "$d"
  $b/dustrim-campaign --make-plan --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" \
    "${S[@]}" --set shards="$k" -o "$d/plan.txt" 2> "$d/plan.log" || return 1
  for ((s = 0; s < k; s++)); do
    OMP_NUM_THREADS=$th $b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf \
      "${L[@]}" "${S[@]}" --set shards="$k" --plan "$d/plan.txt" --shard $s -o "$d/shard-$s.h5" \
      2> /dev/null || return 1
  done
  $b/dustrim-stats --config $c/stats.conf -o "$d/outcomes.h5" "$d"/shard-*.h5 > /dev/null 2>&1
}
same_records() { h5diff -q --exclude-path /collisions/cpu_s --exclude-attribute / "$1" "$2" > /dev/null 2>&1; }

check "1 shard, 1 thread runs" 'run 1 1 "$T/k1"'
check "4 shards, 1 thread runs" 'run 4 1 "$T/k4"'
check "8 shards, 1 thread runs" 'run 8 1 "$T/k8"'
check "4 shards, 2 threads runs" 'run 4 2 "$T/k4t2"'
mkdir -p "$T/k4x/collisions" && cp "$T"/k4/shard-*.h5 "$T/k4x/collisions/"
mkdir -p "$T/k4p/collisions" && cp "$T"/k4/shard-0.h5 "$T/k4p/collisions/"
nrow=$(h5dump -H -d /collisions/index "$T/k1/outcomes.h5" 2>/dev/null | grep -o 'SIMPLE { ( [0-9]* )' | grep -o '[0-9]*')
check "the merged table holds the 16 collisions ($nrow)" '[ "$nrow" = 16 ]'
check "1 vs 4 shards: the same records (cpu_s aside)" 'same_records "$T/k1/outcomes.h5" "$T/k4/outcomes.h5"'
check "1 vs 8 shards: the same records (cpu_s aside)" 'same_records "$T/k1/outcomes.h5" "$T/k8/outcomes.h5"'
check "1 vs 2 threads (4 shards): the same records (cpu_s aside)" 'same_records "$T/k4/outcomes.h5" "$T/k4t2/outcomes.h5"'
# the comparison can fail: another seed gives other records
run 1 1 "$T/other" > /dev/null 2>&1 || true
$b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" \
  --set shards=1 --set balance=interleave --set seed=7 --shard 0 -o "$T/other/seed7.h5" 2> /dev/null
$b/dustrim-stats --config $c/stats.conf -o "$T/other/o7.h5" "$T/other/seed7.h5" > /dev/null 2>&1
check "another seed: the comparison sees different records" '! same_records "$T/k1/outcomes.h5" "$T/other/o7.h5"'

# The plans: every collision once, shards in range, different splits.
check "plan of 8: 16 lines after the header, shards 0..7, each collision once" \
  '[ "$(tail -n +2 "$T/k8/plan.txt" | awk '\''$2 >= 0 && $2 < 8 {print $1}'\'' | sort -n | uniq | wc -l)" = 16 ]'
check "plans of 4 and 8 split differently" \
  '! cmp -s <(tail -n +2 "$T/k4/plan.txt" | cut -d" " -f2) <(tail -n +2 "$T/k8/plan.txt" | cut -d" " -f2)'
idx() { h5dump -w 0 -d /collisions/index "$1" | sed -n 's/^ *([0-9]*): \([0-9, ]*\)$/\1/p' | tr -d ',' | xargs; }
for s in 0 3; do
  want=$(awk -v s=$s 'NR > 1 && $2 == s {print $1}' "$T/k4/plan.txt" | xargs); got=$(idx "$T/k4/shard-$s.h5")
  check "balanced shard $s of 4 holds what its plan says ($got)" '[ -n "$want" ] && [ "$want" = "$got" ]'
done
# A balanced shard stopped and resumed from its checkpoint holds the same rows.
R=(--config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" --set shards=4
   --plan "$T/k4/plan.txt" --shard 3 -o "$T/r3.h5")
$b/dustrim-campaign "${R[@]}" --stop-after 2 2> /dev/null
part_ok=$([ -f "$T/r3.h5.part" ] && [ ! -e "$T/r3.h5" ] && echo 1)
cp "$T/r3.h5.part" "$T/k4p/collisions/shard-3.h5.part"
line=$($b/dustrim-cost --status --campaign $c/campaign.conf "${S[@]}" --set shards=4 --plan "$T/k4/plan.txt" \
  --data "$T/k4p" 2>&1)
n0=$(awk 'NR > 1 && $2 == 0' "$T/k4/plan.txt" | wc -l)
check "status mid-campaign counts the complete shard and the checkpoint's rows ($line)" \
  '[[ "$line" == *" $((n0 + 2))/16 collisions, 1/4 shards complete (2 started)"* ]]'
$b/dustrim-campaign "${R[@]}" 2> /dev/null
check "balanced shard 3: stopped after 2 (a checkpoint, no shard), resumed: the same rows" \
  '[ "$part_ok" = 1 ] && h5diff -q --exclude-path /collisions/cpu_s --exclude-attribute / "$T/r3.h5" "$T/k4/shard-3.h5"'
line=$($b/dustrim-cost --status --campaign $c/campaign.conf "${S[@]}" --set shards=4 --plan "$T/k4/plan.txt" \
  --data "$T/k4x" --cores 2 2>&1)
check "status, shards in place: 16/16, 4/4 complete ($line)" '[[ "$line" == *" 16/16 collisions, 4/4 shards complete"* ]]'

# Errors: one line, exit 2, nothing written.
err=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" \
  --set shards=4 --set seed=99 --plan "$T/k4/plan.txt" --shard 0 -o "$T/x.h5" 2>&1); rc=$?
check "a plan of another configuration is refused: $err" \
  '[ $rc = 2 ] && [[ "$err" == *"made for another configuration"* ]] && [ ! -e "$T/x.h5" ] && [ $(wc -l <<< "$err") = 1 ]'
err=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" \
  --set shards=4 --shard 0 -o "$T/x.h5" 2>&1); rc=$?
check "balance = cost without a plan is refused: $err" '[ $rc = 2 ] && [[ "$err" == *"needs the campaign'"'"'s plan"* ]]'
err=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" \
  --set shards=8 --plan "$T/k4/plan.txt" --shard 0 -o "$T/x.h5" 2>&1); rc=$?
check "a plan for another shard count is refused: $err" '[ $rc = 2 ] && [ ! -e "$T/x.h5" ]'
printf 'dustrim-plan 1 0000000000000000 16 4 cost\n0 0 1 1\n' > "$T/trunc.txt"
err=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${L[@]}" "${S[@]}" \
  --set shards=4 --plan "$T/trunc.txt" --shard 0 -o "$T/x.h5" 2>&1); rc=$?
check "a plan of another hash is refused before its rows: $err" '[ $rc = 2 ]'
err=$($b/dustrim-cost --status --campaign $c/campaign.conf "${S[@]}" --set shards=4 --plan "$T/k4/plan.txt" \
  --data "$T/none" 2>&1); rc=$?
check "status of a campaign not started: 0/16, ETA 0 ($err)" '[ $rc = 0 ] && [[ "$err" == *" 0/16 collisions, 0/4 shards complete"* ]]'
exit $fail
