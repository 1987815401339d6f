#!/usr/bin/env bash
# dustrim-tradeoff from the command line: the light version of the stress
# suite's extremes (a glancing 30 deg impact of an aggregate at 100 m/s and
# a 0.01 m/s monomer, on a 150-grain test pile, 40 ns each), the outputs,
# the reference cache, and every input error -> exit 2 with one line.
set -u
P=build/bin/dustrim-tradeoff
T=$(mktemp -d /tmp/dustrim-tradeoff-cli.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
. tests/stress/extremes.sh

build/bin/dustrim-benchscene --set n=150 --set pile_radius=10e-6 --set rmax=2e-6 \
  -o "$T/piles.h5" --projectiles-out "$T/proj.h5" > /dev/null
C=pipeline/config/smoke/collide.conf
# 100 m/s, 30 deg, the 7-monomer aggregate: 40 ns covers the first contact
# and the projectile's crossing of the top grains (4 um at 100 m/s).
extreme_run "$T" glancing100 "$T/piles.h5" "$T/proj.h5" 100 $C \
  "$(printf 'monomer_q = none\naggregate_q = 1\nangle = 30\ncommon = run.t_end=4e-8')"
check "glancing 100 m/s run: exit 0" '[ $? -eq 0 ]'
extreme_check "$T/glancing100.runs" 0.01 5e-16 4 5 0.05
# 0.01 m/s monomer: placed 0.1 nm above the pile (projectile.gap) so that it
# touches within the 40 ns.
extreme_run "$T" slow001 "$T/piles.h5" "$T/proj.h5" 0.01 $C \
  "$(printf 'monomer_q = 0\naggregate_q = none\nangle = 0\ncommon = run.t_end=4e-8 projectile.gap=1e-10')"
check "0.01 m/s monomer run: exit 0" '[ $? -eq 0 ]'
extreme_check "$T/slow001.runs" 0.01 5e-16 4 5 0.05

# Outputs and the cache.
A=(--config "$T/glancing100.tradeoff.conf" --collide $C --campaign "$T/glancing100.campaign.conf"
   --piles "$T/piles.h5" --projectiles "$T/proj.h5")
$P "${A[@]}" -o "$T/t.h5" --table "$T/t.dat" --macros "$T/m.tex" --cache "$T/ref.h5" \
  > "$T/out1" 2> "$T/err1"
check "a run writes the h5, table and macros (no .tmp left)" \
  '[ -f "$T/t.h5" ] && [ -f "$T/t.dat" ] && [ -f "$T/m.tex" ] && ! ls "$T"/*.tmp* 2>/dev/null'
check "schema dustrim-tradeoff v1 with provenance" \
  'h5dump -a /schema -a /config_hash "$T/t.h5" | grep -q dustrim-tradeoff'
check "the table has the reference and the default" \
  '[ "$(grep -vc "^#" "$T/t.dat")" = 2 ] && grep -q "^0 reference " "$T/t.dat" && grep -q "^1 default " "$T/t.dat"'
check "macros: \\TradeoffDefaultSpeedup and \\TradeoffDefaultMaxBinError" \
  'grep -q "TradeoffDefaultSpeedupCPU}{" "$T/m.tex" && grep -q "TradeoffDefaultMaxBinError}{" "$T/m.tex"'
$P "${A[@]}" -o "$T/t2.h5" --cache "$T/ref.h5" --set 's1=fine: model.dt_factor=0.015' \
  > "$T/out2" 2> "$T/err2"
check "adding a setting runs only the new one (reference and default from the cache)" \
  'grep -q "1 of 1 reference runs and 1 of 2 setting runs from the cache" "$T/err2" && grep -q "^fine " "$T/out2"'
$P "${A[@]}" -o "$T/t3.h5" --cache "$T/ref.h5" --set 's1=fine: model.dt_factor=0.015' \
  > "$T/out3" 2> "$T/err3"
check "an unchanged rerun reads every run from the cache" \
  'grep -q "1 of 1 reference runs and 2 of 2 setting runs from the cache" "$T/err3"'
$P "${A[@]}" -o "$T/t4.h5" --cache "$T/ref.h5" --set 'angle=20' > /dev/null 2>&1
$P "${A[@]}" -o "$T/t5.h5" --cache "$T/ref.h5" --set 's1=fine: model.dt_factor=0.015' \
  > /dev/null 2> "$T/err5"
check "runs of other cases stay in the cache (a different angle does not evict them)" \
  'grep -q "1 of 1 reference runs and 2 of 2 setting runs from the cache" "$T/err5"'
check "the cached reference gives the same table row" \
  '[ "$(grep "^reference" "$T/out1" | awk "{print \$3}")" = "$(grep "^reference" "$T/out2" | awk "{print \$3}")" ]'

# The high-KE part (issue 14) on the test pile: the 7-monomer aggregate at 20
# and 100 m/s after one low case (the smallest monomer at 1 m/s, the log
# midpoint of 0.01-100 m/s); dt04 is not in select.high_settings, adapt is.
cat > "$T/hi.campaign.conf" <<CONF
[campaign]
speed_min = 0.01
speed_max = 100
monomer_fraction = 0.5
CONF
cat > "$T/hi.tradeoff.conf" <<CONF
[select]
porosity_q = 0
thickness_q = 0
monomer_q = 0
aggregate_q = none
speeds = 1
common = run.t_end=1e-8
high_aggregate_q = 1
high_speeds = 20 100
high_settings = adapt
[reference]
sets = model.dt_factor=0.01 model.eta_factor=0.05 model.dt_adapt=false speed.depart=false
[stats]
ke_edges = 1e-30 1e-13 1
[settings]
s1 = dt04: model.dt_factor=0.04
s2 = adapt: model.dt_adapt=true
CONF
H=(--config "$T/hi.tradeoff.conf" --collide $C --campaign "$T/hi.campaign.conf"
   --piles "$T/piles.h5" --projectiles "$T/proj.h5")
OMP_NUM_THREADS=2 $P "${H[@]}" -o "$T/hi.h5" --table "$T/hi.dat" --macros "$T/hi.tex" \
  --runs "$T/hi.runs" --cache "$T/hi-ref.h5" > "$T/hi.out" 2>&1
check "high-KE run: exit 0" '[ $? -eq 0 ]'
col() { h5dump -y -w 0 -d "$2" -o "$T/col.txt" "$1" > /dev/null && tr -d ',' < "$T/col.txt" | xargs; }
check "three cases, the last two of the high-KE part ($(col "$T/hi.h5" /cases/high))" \
  '[ "$(col "$T/hi.h5" /cases/high)" = "0 1 1" ]'
check "high-KE speeds 20 and 100 m/s, aggregate, top stratum" \
  '[ "$(col "$T/hi.h5" /cases/speed | cut -d" " -f2-)" = "20 100" ] && [ "$(col "$T/hi.h5" /cases/aggregate)" = "0 1 1" ] && [ "$(col "$T/hi.h5" /cases/bin)" = "0 1 1" ]'
ke=$(col "$T/hi.h5" /cases/ke)
check "KE m v^2/2 grows as v^2 between 20 and 100 m/s ($ke)" \
  'echo $ke | awk "{r = \$3 / \$2; exit !(r > 24.999 && r < 25.001 && \$2 > 1e-13)}"'
OMP_NUM_THREADS=1 $P "${H[@]}" -o "$T/hi1.h5" --table "$T/hi1.dat" --cache "$T/hi1-ref.h5" > /dev/null 2>&1
check "the selection and outcomes do not depend on the thread count (/cases, /runs/q, /settings/stratum_error)" \
  'h5diff -q "$T/hi.h5" "$T/hi1.h5" /cases /cases && h5diff -q "$T/hi.h5" "$T/hi1.h5" /runs/q /runs/q && h5diff -q "$T/hi.h5" "$T/hi1.h5" /settings/stratum_error /settings/stratum_error'
check "the table has a per-stratum error column for each of the 2 strata" \
  'grep -q "^# strata 2 first_column 16" "$T/hi.dat" && grep -q " err_ke0 err_ke1 goal_ke0 goal_ke1 noise_ke0 noise_ke1$" "$T/hi.dat" && grep -q "^# stratum 1 1e-13 1 J" "$T/hi.dat"'
check "the per-stratum goal and noise columns start where the header says (the reference: 0; noise nan in stratum 0, one case)" \
  'grep -q "^# stratum_goal first_column 18 " "$T/hi.dat" && grep -q "^# stratum_noise first_column 20 " "$T/hi.dat" && awk "\$2 == \"reference\" {f = 1; ok = \$18 == 0 && \$19 == 0 && \$20 == \"nan\" && \$21 == 0} END {exit !(f && ok)}" "$T/hi.dat"'
check "dt04 ran no high-KE case: '-' in its top stratum; adapt and the default have a number" \
  'awk "\$2 == \"dt04\" {f = 1; ok = \$17 == \"-\" && \$16 != \"-\" && \$19 == \"-\" && \$21 == \"-\"} END {exit !(f && ok)}" "$T/hi.dat" && awk "\$2 == \"adapt\" || \$2 == \"default\" {n++; if (\$17 == \"-\" || \$19 == \"-\" || NF != 21) exit 1} END {exit n != 2}" "$T/hi.dat"'
check "the best setting, dt04, is said to have skipped the high-KE part" \
  'grep -q "TradeoffBestName}{dt04}" "$T/hi.tex" && grep -q "TradeoffBestSentence}{.*it was not run on the high-energy part" "$T/hi.tex"'
check "the runs table marks dt04's high-KE runs not run (status -1), no others" \
  '[ "$(awk "!/^#/ && \$9 == -1 {printf \"%s:%s \", \$2, \$3}" "$T/hi.runs")" = "dt04:1 dt04:2 " ]'
check "macros: 2 high-KE collisions, 2 settings run there (default, adapt)" \
  'grep -q "TradeoffNHighKE}{2}" "$T/hi.tex" && grep -q "TradeoffNHighKESettings}{2}" "$T/hi.tex" && grep -q "TradeoffDefaultTopStratumError}{" "$T/hi.tex" && grep -q "TradeoffDefaultStrataGoal}{" "$T/hi.tex" && grep -q "TradeoffNUnresolvedMisses}{[0-9]" "$T/hi.tex"'

# Input errors: exit 2, one line naming the problem.
err() {
  local what=$1 want=$2; shift 2
  local out
  out=$("$@" 2>&1 > /dev/null); local rc=$?
  check "$what: exit 2 and '$want'" '[ $rc -eq 2 ] && [[ "$out" == *"$want"* ]] && [ "$(echo "$out" | wc -l)" = 1 ]'
}
err "missing --collide" "--collide is required" $P --config "$T/glancing100.tradeoff.conf"
err "unknown option" "unknown option" $P "${A[@]}" -o "$T/x.h5" --frobnicate 1
err "bad setting" "not a key=value" $P "${A[@]}" -o "$T/x.h5" --set 's1=x: model.dt_factor'
err "unknown engine key in a setting" "setting 'x'" $P "${A[@]}" -o "$T/x.h5" --set 's1=x: model.nosuchkey=1'
err "engine value out of range" "dt_factor" $P "${A[@]}" -o "$T/x.h5" --set 's1=x: model.dt_factor=-1'
err "quantile outside [0, 1]" "outside [0, 1]" $P "${A[@]}" -o "$T/x.h5" --set porosity_q=2
err "no pile small enough" "max_pile_grains" $P "${A[@]}" -o "$T/x.h5" --set max_pile_grains=10
err "high-KE: an unknown setting name" "select.high_settings: 'nosuch'" $P "${H[@]}" -o "$T/x.h5" --set 'high_settings=adapt nosuch'
err "high-KE: a speed outside the campaign's range" "select.high_speeds: 500 m/s is outside" $P "${H[@]}" -o "$T/x.h5" --set 'high_speeds=20 500'
err "high-KE: a quantile outside [0, 1]" "select.high_aggregate_q: 1.5 is outside" $P "${H[@]}" -o "$T/x.h5" --set high_aggregate_q=1.5
err "high-KE: no pile under its cap" "select.high_max_pile_grains" $P "${H[@]}" -o "$T/x.h5" --set high_max_pile_grains=10
err "missing library" "nosuch.h5" $P --config "$T/glancing100.tradeoff.conf" --collide $C \
  --campaign "$T/glancing100.campaign.conf" --piles "$T/nosuch.h5" --projectiles "$T/proj.h5" -o "$T/x.h5"
check "no output after a failed run" '[ ! -e "$T/x.h5" ]'
$P --help | grep -q "usage: dustrim-tradeoff"
check "--help" '[ $? -eq 0 ]'
$P --config-doc | grep -q "porosity_q"
check "--config-doc lists the keys" '[ $? -eq 0 ]'
exit $fail
