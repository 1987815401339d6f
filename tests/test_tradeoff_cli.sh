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
err "missing library" "nosuch.h5" $P --config "$T/glancing100.tradeoff.conf" --collide $C \
  --campaign "$T/glancing100.campaign.conf" --piles "$T/nosuch.h5" --projectiles "$T/proj.h5" -o "$T/x.h5"
check "no output after a failed run" '[ ! -e "$T/x.h5" ]'
$P --help | grep -q "usage: dustrim-tradeoff"
check "--help" '[ $? -eq 0 ]'
$P --config-doc | grep -q "porosity_q"
check "--config-doc lists the keys" '[ $? -eq 0 ]'
exit $fail
