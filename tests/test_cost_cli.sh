#!/usr/bin/env bash
# dustrim-cost from the command line (issue 17): --estimate prints the CPU,
# the held-out error and one row per core count with known relations
# (CPU/cores = CPU / cores; the wall is at least CPU/cores and at least the
# costliest collision); --fit refits from records (checkpoints included) and
# the refit model is loadable; --print-slurm gives the Slurm resources from
# cluster.conf and the plan; dustrim-campaign --print-make the make
# variables; and every input error -> exit 2 with one line.
set -u
b=build/bin; c=pipeline/config/smoke
T=$(mktemp -d /tmp/dustrim-cost-cli.XXXXXX)
# The run configs name their material as ../materials/ice.conf (relative to
# the config's folder): copies of them in $T find it there.
cp -r pipeline/config/materials "$T/materials"
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
err1() { local o rc; o=$("$@" 2>&1); rc=$?; [ $rc = 2 ] && [ "$(wc -l <<< "$o")" = 1 ] && echo "$o"; }
$b/dustrim-pile --config $c/pile.conf --set library.count=2 -o "$T/piles.h5" 2> /dev/null
$b/dustrim-agg --config $c/agg.conf -o "$T/proj.h5" 2> /dev/null
R=(--config $c/collide.conf --campaign $c/campaign.conf --piles "$T/piles.h5" --projectiles "$T/proj.h5")
out=$($b/dustrim-cost --estimate "${R[@]}" --cores 1,2,1000 --set collisions=40 --set strata_ke=none --set strata_counts=none --set shards=4 2>&1); rc=$?
echo "$out" | sed 's/^/# /'
check "estimate runs (exit 0)" '[ $rc = 0 ]'
check "estimate names the held-out error and the fitted records" '[[ "$out" == *"held-out error ("*" records, every 4th): rms "* ]]'
row() { echo "$out" | awk -v p="$1" '$1 == p && $2 == 4 {print $3, $4, $5, $6}'; }
cpu_s=$(echo "$out" | sed -n 's/.*predicted CPU: \([0-9.e+-]*\) h.*/\1/p' | awk '{print $1 * 3600}')
max=$(echo "$out" | sed -n 's/.*costliest collision \([0-9.e+-]*\) s.*/\1/p')
# units: values printed as "X s" or "X h"
secs() { awk -v v="$1" -v u="$2" 'BEGIN {print (u == "h") ? v * 3600 : v}'; }
r1=($(echo "$out" | awk '$1 == 1 && $2 == 4 {print $3, $4, $5, $6}'))
r2=($(echo "$out" | awk '$1 == 2 && $2 == 4 {print $3, $4, $5, $6}'))
r3=($(echo "$out" | awk '$1 == 1000 && $2 == 4 {print $3, $4, $5, $6}'))
c1=$(secs "${r1[0]}" "${r1[1]}"); w1=$(secs "${r1[2]}" "${r1[3]}")
c2=$(secs "${r2[0]}" "${r2[1]}"); w2=$(secs "${r2[2]}" "${r2[3]}")
w3=$(secs "${r3[2]}" "${r3[3]}")
check "1 core: CPU/cores = wall = the CPU ($c1 s, $w1 s, CPU $cpu_s s)" \
  'awk -v a="$c1" -v b="$w1" -v c="$cpu_s" "BEGIN {exit !(a > 0 && (a - b)^2 < (1e-2 * a)^2 && (a - c)^2 < (1e-2 * a)^2)}"'
check "2 cores: CPU/cores is half the CPU, the wall at least that ($c2 s, $w2 s)" \
  'awk -v a="$c2" -v b="$w2" -v c="$c1" "BEGIN {exit !((a - c / 2)^2 < (1e-2 * a)^2 && b >= a * 0.999)}"'
check "1000 cores, 4 shards: the wall is at least the costliest collision ($w3 s >= $max s)" \
  'awk -v a="$w3" -v m="$max" "BEGIN {exit !(a >= m * 0.999)}"'

# --fit from a shard and a checkpoint (the .part rows count)
mkdir -p "$T/run/collisions"; cp "$T/piles.h5" "$T/proj.h5" "$T/run/"; mv "$T/run/proj.h5" "$T/run/projectiles.h5"
S=(--set run.t_end=5e-8 --set collisions=24 --set strata_ke=none --set strata_counts=none --set shards=2 --set balance=interleave)
$b/dustrim-campaign "${R[@]}" "${S[@]}" --shard 0 -o "$T/run/collisions/shard-0.h5" 2> /dev/null
$b/dustrim-campaign "${R[@]}" "${S[@]}" --shard 1 --stop-after 5 -o "$T/run/collisions/shard-1.h5" 2> /dev/null
mkdir -p "$T/conf"; cp $c/collide.conf "$T/conf/"; sed -i 's/^t_end = .*/t_end = 5e-8/' "$T/conf/collide.conf"
line=$($b/dustrim-cost --fit --train "$T/conf:$T/run" -o "$T/cost.conf" 2>&1); rc=$?
check "fit reads the shard and the checkpoint: 17 records ($line)" '[ $rc = 0 ] && [[ "$line" == *"(17 records)"* ]]'
out2=$($b/dustrim-cost --estimate "${R[@]}" --model "$T/cost.conf" --cores 2 2>&1)
check "the refit model prices a campaign" '[[ "$out2" == *"predicted CPU:"* ]]'

# --measured: the same records by KE decade, and a design priced at their means
out3=$($b/dustrim-cost --measured --data "$T/run" 2>&1); rc=$?
echo "$out3" | sed 's/^/# /'
tot=$(echo "$out3" | sed -n 's/^# .*: \([0-9]*\) collisions, \([0-9.e+-]*\) CPU s in all.*/\1 \2/p')
rows=$(echo "$out3" | awk -F'|' '$2 ~ /1e/ {n += $3 + $4} END {print n + 0}')
check "measured: 17 records (shard and checkpoint), the decade rows add up to them ($tot; $rows)" \
  '[ $rc = 0 ] && [ "${tot%% *}" = 17 ] && [ "$rows" = 17 ]'
check "measured: an unstratified campaign has no design to price" \
  '$b/dustrim-cost --measured --data "$T/run" --campaign $c/campaign.conf --set strata_ke=none --set strata_counts=none | grep -q "is not stratified"'
out4=$($b/dustrim-cost --measured --data "$T/run" --campaign $c/campaign.conf --set collisions=64 \
  --set "strata_ke=1e-30 1" --set strata_counts=64 2>&1)
price=$(echo "$out4" | sed -n 's/^# the design.s price: \([0-9.e+-]*\) CPU s.*/\1/p')
check "measured: one stratum over every KE costs 64 x the mean CPU ($price against 64 x ${tot#* } / 17)" \
  'awk -v p="$price" -v t="${tot#* }" "BEGIN {q = 64 * t / 17; exit !(p > 0 && (p - q)^2 < (2e-3 * q)^2)}"'
out5=$($b/dustrim-cost --measured --data "$T/run" --campaign $c/campaign.conf --set collisions=64 \
  --set "strata_ke=1e-30 1 2" --set "strata_counts=32 32" 2>&1)
check "measured: a stratum without a record makes the price a lower bound" \
  '[[ "$out5" == *"price: at least "*"left out"* ]]'
cp "$T/run/collisions/shard-0.h5" "$T/run/collisions/shard-1.h5"  # an earlier run's shard 1, being rerun
out6=$($b/dustrim-cost --measured --data "$T/run" 2>&1)
check "measured: a shard being rerun counts its checkpoint, not the earlier file (17 records)" \
  '[[ "$out6" == *": 17 collisions, "* ]]'
rm "$T/run/collisions/shard-1.h5"
check "measured: a key that is no campaign key refused" 'err1 $b/dustrim-cost --measured --data "$T/run" --campaign $c/campaign.conf --set strata_cnts=3 | grep -q "strata_cnts=3: not a campaign key"'
check "measured: --set without --campaign refused" 'err1 $b/dustrim-cost --measured --data "$T/run" --set collisions=3 | grep -q "needs --campaign"'
check "measured: a folder without records refused" 'err1 $b/dustrim-cost --measured --data "$T/conf" | grep -q "no records"'

# Slurm resources from cluster.conf and the plan
$b/dustrim-campaign "${R[@]}" --make-plan -o "$T/plan.txt" 2> /dev/null
res=$($b/dustrim-cost --print-slurm --campaign $c/campaign.conf --plan "$T/plan.txt" --cluster $c/cluster.conf)
echo "$res" | sed 's/^/# /'
check "print-slurm: partition and account unset (-), memory, cpus, shards" \
  '[[ "$res" == *"SLURM_PARTITION='"''"'"* && "$res" == *"SLURM_MEM='"'2G'"'"* && "$res" == *"SLURM_CPUS=1"* && "$res" == *"NSHARDS=2"* ]]'
check "print-slurm: a tiny campaign gets time_min (10 min) per task, final_time (1 h) for the rest" \
  '[[ "$res" == *"SLURM_TIME=0:10:00"* && "$res" == *"SLURM_FINAL_TIME=1:00:00"* ]]'
res=$($b/dustrim-cost --print-slurm --campaign $c/campaign.conf --plan "$T/plan.txt" --cluster $c/cluster.conf \
  --set partition=gpu --set time_min=5400 2>&1); rc=$?
check "print-slurm with --set: partition, time_min 5400 s -> 1:30:00" \
  '[ $rc = 0 ] && [[ "$res" == *"SLURM_PARTITION='"'gpu'"'"* ]] && [[ "$res" == *"SLURM_TIME=1:30:00"* ]]'
mk=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf --print-make --set shards=010)
check "print-make: shards = 010 is ten (SHARD_IDS 0 .. 9)" \
  '[[ "$mk" == *"NSHARDS := 10"* && "$mk" == *"SHARD_IDS := 0 1 2 3 4 5 6 7 8 9"$'"'"'\n'"'"'* ]]'

# Make asks the program (issue 17: 2-collide.mk read shards with sed, so
# 010 was octal 8 to bash and a missing line meant synthetic shards).
cp -r $c "$T/mk"; sed -i 's/^shards = .*/shards = 010/' "$T/mk/campaign.conf"
MKV=(env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s --no-print-directory RUN=smoke CONF="$T/mk" DATA="$T/mkdata" --eval 'pt-shards: ; @echo $(words $(SHARDS)) $(STATS_SYNTHETIC)')
got=$("${MKV[@]}" pt-shards 2>&1)
check "make: shards = 010 gives 10 shard targets, real (not synthetic) input ($got)" '[ "$got" = "10 0" ]'
# 08 is no octal number at all: bash arithmetic failed on it, and the sed
# reading switched quietly to synthetic shards
sed -i 's/^shards = .*/shards = 08/' "$T/mk/campaign.conf"
got=$("${MKV[@]}" pt-shards 2>&1)
check "make: shards = 08 gives 8 shard targets, real (not synthetic) input ($got)" '[ "$got" = "8 0" ]'
sed -i '/^shards = /d' "$T/mk/campaign.conf"
got=$("${MKV[@]}" pt-shards 2>&1)
check "make: no shards line gives the documented default, 2 ($got)" '[ "$got" = "2 0" ]'
sed -i 's/^\[campaign\]$/[campaign]\nshards = 0x64/' "$T/mk/campaign.conf"
got=$("${MKV[@]}" pt-shards 2>&1); rc=$?
check "make: shards = 0x64 stops make with the parser's message, nothing half-written" \
  '[ $rc != 0 ] && [[ "$got" == *"campaign.shards: '"'0x64'"': numbers are decimal"* ]] && [ ! -e "$T/mkdata/collisions/collide.mk.tmp" ]'

# Errors: exit 2, one line (err1 above).
check "print-make: shards = 0x64 refused" 'err1 $b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf --print-make --set shards=0x64 | grep -q "numbers are decimal"'
check "--cores 2,,3 refused" 'err1 $b/dustrim-cost --estimate "${R[@]}" --cores 2,,3 | grep -q "comma list of core counts"'
check "--cores 0 refused" 'err1 $b/dustrim-cost --estimate "${R[@]}" --cores 0 | grep -q "comma list"'
check "two modes refused" 'err1 $b/dustrim-cost --estimate --fit "${R[@]}" | grep -q "exactly one of"'
check "a missing model file refused" 'err1 $b/dustrim-cost --estimate "${R[@]}" --model "$T/none.conf" | grep -q "none.conf"'
check "--train without a colon refused" 'err1 $b/dustrim-cost --fit --train "$T/run" -o "$T/x.conf" | grep -q "CONFDIR:DATADIR"'
check "--train of a folder without records refused" 'err1 $b/dustrim-cost --fit --train "$T/conf:$T/conf" -o "$T/x.conf" | grep -qE "cannot|no records"'
printf '[cluster]\ncpus = 0\n' > "$T/bad.conf"
check "cluster.cpus = 0 refused with file and line" 'err1 $b/dustrim-cost --print-slurm --campaign $c/campaign.conf --plan "$T/plan.txt" --cluster "$T/bad.conf" | grep -q "bad.conf:2: cluster.cpus"'
check "a plan for another shard count refused by print-slurm" 'err1 $b/dustrim-cost --print-slurm --campaign $c/campaign.conf --set shards=3 --plan "$T/plan.txt" --cluster $c/cluster.conf | grep -q "campaign has"'
# --size-classes: one row per pile of the library, gains between 1 and the
# continuous bound, the all-grains row weighted by the piles' grains.
sc=$($b/dustrim-cost --size-classes --piles "$T/piles.h5" 2>&1); rc=$?
echo "$sc" | sed 's/^/# /'
check "size-classes runs (exit 0)" '[ $rc = 0 ]'
check "size-classes: one row per pile (2)" '[ "$(echo "$sc" | grep -vc "^#")" = 2 ]'
check "size-classes: 1 <= gain with classes <= continuous, share in [0, 1]" \
  'echo "$sc" | awk "!/^#/ {if (\$6 < 1 || \$6 > \$7 || \$5 < 0 || \$5 > 1) bad = 1; n++} END {exit bad || n != 2}"'
check "size-classes: the all-grains row" '[[ "$sc" == *"# all "*" grains: share in the finest class "*", gain with classes "* ]]'
sc3=$($b/dustrim-cost --size-classes --piles "$T/piles.h5" --class-ratio 1e3 | grep -v "^#" | awk "{print \$6}" | sort -u)
check "size-classes at ratio 1e3: one class, no gain (got $sc3)" '[ "$sc3" = "1.0000" ]'
check "--class-ratio 1 refused" 'err1 $b/dustrim-cost --size-classes --piles "$T/piles.h5" --class-ratio 1 | grep -q "must be > 1"'
check "--size-classes without --piles refused" 'err1 $b/dustrim-cost --size-classes | grep -q "piles is required"'
check "--size-classes of a missing file refused, naming it" 'err1 $b/dustrim-cost --size-classes --piles "$T/none.h5" | grep -q "none.h5"'
exit $fail
