#!/usr/bin/env bash
# dustrim-sensitivity from the command line (issue 13, item 5): two
# reference cases on a 150-grain test pile (a monomer and an aggregate at 1
# m/s, 40 ns each), run unchanged and under two variants; the outputs, the
# "key*=factor" form resolved against the material, dustrim-stats
# --sensitivity adding one claims.dat column per variant, and every input
# error -> exit 2 with one line naming the key or value, nothing written.
set -u
P=build/bin/dustrim-sensitivity
S=build/bin/dustrim-stats
T=$(mktemp -d /tmp/dustrim-sensitivity-cli.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

build/bin/dustrim-benchscene --set n=150 --set pile_radius=10e-6 --set rmax=2e-6 \
  -o "$T/piles.h5" --projectiles-out "$T/proj.h5" > /dev/null
C=pipeline/config/smoke/collide.conf
printf '[campaign]\nspeed_min = 1\nspeed_max = 1\nmonomer_fraction = 0.5\n' > "$T/campaign.conf"
printf '[select]\nporosity_q = 0\nthickness_q = 0\nmonomer_q = 0.5\naggregate_q = 0.5\nspeeds = 1\nangle = 0\n' \
  > "$T/tradeoff.conf"
cat > "$T/sens.conf" <<'CONF'
[run]
common = run.t_end=4e-8
[variants]
v1 = A_double: A*=2
v2 = eta_fixed: model.eta_time=0.1
CONF
A=(--config "$T/sens.conf" --tradeoff "$T/tradeoff.conf" --collide $C --campaign "$T/campaign.conf"
   --piles "$T/piles.h5" --projectiles "$T/proj.h5")
$P "${A[@]}" -o "$T/s.h5" --runs "$T/runs.dat" --macros "$T/m.tex" > "$T/out" 2> "$T/err"
check "a run exits 0 and writes the h5, the runs table and the macros (no .tmp left)" \
  '[ $? = 0 ] && [ -f "$T/s.h5" ] && [ -f "$T/runs.dat" ] && [ -f "$T/m.tex" ] && ! ls "$T"/*.tmp* 2>/dev/null'
check "schema dustrim-sensitivity v1 with 2 variants of 2 cases" \
  'h5dump -a /schema -a /variants -a /cases "$T/s.h5" | grep -q dustrim-sensitivity &&
   h5dump -a /variants "$T/s.h5" | grep -q "(0): 2" && h5dump -a /cases "$T/s.h5" | grep -q "(0): 2"'
check "the runs table: base and each variant on both cases (6 rows)" \
  '[ "$(grep -vc "^#" "$T/runs.dat")" = 6 ] && [ "$(grep -c "^base " "$T/runs.dat")" = 2 ] &&
   [ "$(grep -c "^A_double " "$T/runs.dat")" = 2 ]'
# ice.conf's A = 2.56e-10 s, doubled
check "A*=2 is resolved against the material: A=5.12e-10" \
  'grep -q "^# variant A_double: A=5.12e-10$" "$T/runs.dat" && grep -q "^# variant eta_fixed: model.eta_time=0.1$" "$T/runs.dat"'
check "every run ran to the end (status 0)" \
  '[ "$(awk "!/^#/ && \$9 != 0" "$T/runs.dat" | wc -l)" = 0 ]'
check "macros: the cost" 'grep -q "SensitivityVariantCPU}{" "$T/m.tex" && grep -q "SensitivityRunsStopped}{0}" "$T/m.tex"'
$P "${A[@]}" -o "$T/s2.h5" --cache "$T/c2.h5" > /dev/null 2> "$T/err2"
check "reproducible: a second run (an empty cache) gives the same outcomes (cpu_s aside)" \
  'h5diff --exclude-path /collisions/cpu_s "$T/s.h5" "$T/s2.h5" > /dev/null && ! grep -q "from the cache" "$T/err2"'
check "the default cache beside the output: sensitivity-cache.h5 for s.h5" '[ -f "$T/s-cache.h5" ]'
$P "${A[@]}" -o "$T/s3.h5" --cache "$T/c2.h5" --set 'v3=xi_double: xi*=2' --runs "$T/runs3.dat" \
  > "$T/out3" 2> "$T/err3"
check "adding a variant runs only the new one (the base and the others from the cache)" \
  'grep -q "2 of 2 base runs and 4 of 6 variant runs from the cache" "$T/err3" && grep -q "^xi_double " "$T/out3"'
check "the cached runs give the rows computed before (the runs table, cpu_s aside)" \
  'diff <(awk "!/^#/ {\$10 = \"\"; print}" "$T/runs.dat") \
        <(awk "!/^#/ && \$1 != \"xi_double\" {\$10 = \"\"; print}" "$T/runs3.dat") > /dev/null &&
   [ "$(grep -c "^xi_double " "$T/runs3.dat")" = 2 ]'
$P "${A[@]}" -o "$T/s4.h5" --cache "$T/c2.h5" --set 'v3=xi_double: xi*=2' > /dev/null 2> "$T/err4"
check "an unchanged rerun reads every run from the cache" \
  'grep -q "2 of 2 base runs and 6 of 6 variant runs from the cache" "$T/err4" &&
   h5diff --exclude-attribute / "$T/s3.h5" "$T/s4.h5" > /dev/null'
$P "${A[@]}" -o "$T/s5.h5" --cache "$T/c2.h5" --set 'v1=A_double: A*=3' > /dev/null 2> "$T/err5"
check "a changed variant is rerun (its key is its resolved configuration)" \
  'grep -q "2 of 2 base runs and 2 of 4 variant runs from the cache" "$T/err5"'

# The stats stage with the runs: one column per variant after the 27.
mkdir -p "$T/st" "$T/st0" "$T/st1"
build/bin/dustrim-synth-shards --set synthetic.collisions=60 --set synthetic.shards=1 -o "$T/sh" 2> /dev/null
$S -o "$T/st/outcomes.h5" --sensitivity "$T/s.h5" "$T/sh" > /dev/null 2> "$T/serr"
check "dustrim-stats --sensitivity: exit 0" '[ $? = 0 ] && [ -f "$T/st/tables/claims.dat" ]'
check "claims.dat: every row has 27 + 2 columns, words holds, flips:*, unsure:* or unmeasured in 28-29" \
  'awk "!/^#/ {if (NF != 29) b++; for (k = 28; k <= 29; k++) if (\$k !~ /^(holds|(flips|unsure):(agrees|disagrees|untestable)|unmeasured)\$/) b++; r++} END {exit !(r > 0 && b == 0)}" "$T/st/tables/claims.dat"'
check "claims.dat's header names columns 28 and 29 after the 27 of the claims" \
  'grep -q " 27 res_verdict (- none)\$" "$T/st/tables/claims.dat" && grep -q "^# 28 A_double: " "$T/st/tables/claims.dat" && grep -q "^# 29 eta_fixed: " "$T/st/tables/claims.dat"'
check "claims-sensitivity.dat: one row per claims row and variant" \
  '[ "$(grep -vc "^#" "$T/st/tables/claims-sensitivity.dat")" = $((2 * $(grep -vc "^#" "$T/st/tables/claims.dat"))) ]'
check "the macros: the table head and the variant count" \
  'grep -qF "SensitivityTableHead}{ & \\rotatebox{90}{\\scriptsize\\texttt{A\\_double}} & \\rotatebox{90}{\\scriptsize\\texttt{eta\\_fixed}}}" "$T/st/stats-macros.tex" &&
   grep -q "SensitivityNVariants}{2}" "$T/st/stats-macros.tex"'
$S -o "$T/st0/outcomes.h5" "$T/sh" > /dev/null 2>&1
check "without --sensitivity: 27 columns, none named 28, and the sensitivity macros still defined" \
  '! grep -q "^# 28 " "$T/st0/tables/claims.dat" && awk "!/^#/ && NF != 27 {b++} END {exit b > 0}" "$T/st0/tables/claims.dat" && grep -q "SensitivityNVariants}{0}" "$T/st0/stats-macros.tex"'
$S -o "$T/st1/outcomes.h5" --sensitivity "$T/runs.dat" "$T/sh" > /dev/null 2> "$T/e1"
rc=$?
check "dustrim-stats --sensitivity with a file that is not one: exit 2, one line, nothing written" \
  '[ $rc = 2 ] && [ "$(wc -l < "$T/e1")" = 1 ] && grep -q "runs.dat" "$T/e1" && [ -z "$(ls -A "$T/st1")" ]'

# Input errors: exit 2, one line naming what is wrong, no output.
err_case() { # name "--set ..." pattern
  local name=$1 set=$2 pat=$3 rc
  $P "${A[@]}" -o "$T/bad.h5" --set "$set" > /dev/null 2> "$T/e"; rc=$?
  check "$name: exit 2, one line naming it, nothing written ($(head -c 150 "$T/e"))" \
    '[ $rc = 2 ] && [ "$(wc -l < "$T/e")" = 1 ] && grep -q -- "$pat" "$T/e" && [ ! -e "$T/bad.h5" ]'
}
err_case "a variant of an unknown key" "v3=bad: bogus=1" "variant 'bad'.*bogus"
err_case "a factor of an unknown key" "v3=bad: nokey*=2" "variant 'bad'.*nokey"
err_case "a negative factor" "v3=bad: A*=-1" "variant 'bad': A\*=-1"
err_case "a factor that is no number" "v3=bad: A*=two" "A\*=two"
err_case "a factor of a text key" "v3=bad: model.law*=2" "model.law"
err_case "a value out of range" "v3=bad: A=-1" "variant 'bad'.*A"
err_case "an assignment without =" "v3=bad: A" "'A' is not a key=value"
err_case "a slot without a name" "v3=A=2" "name: key=value"
err_case "a name used twice" "v3=A_double: A=1e-10" "A_double' is used twice"
err_case "the name base" "v3=base: A=1e-10" "'base' names the unchanged runs"
err_case "run.cases not a choice" "run.cases=some" "run.cases"
err_case "a bad common assignment" "run.common=model.dt_factor=abc" "dt_factor"
$P "${A[@]}" -o "$T/bad.h5" --set v1=none --set v2=none > /dev/null 2> "$T/e"; rc=$?
check "no variant at all: exit 2, one line" '[ $rc = 2 ] && [ "$(wc -l < "$T/e")" = 1 ] && grep -q "no variant" "$T/e"'
$P "${A[@]}" -o "$T/bad.h5" --set run.cases=high > /dev/null 2> "$T/e"; rc=$?
check "run.cases = high with no high-KE part: exit 2, says so" \
  '[ $rc = 2 ] && grep -q "keeps none" "$T/e" && [ ! -e "$T/bad.h5" ]'
$P --config "$T/sens.conf" -o "$T/bad.h5" > /dev/null 2> "$T/e"; rc=$?
check "a missing --tradeoff: exit 2, named" '[ $rc = 2 ] && grep -q -- "--tradeoff" "$T/e"'
$P --help > "$T/h"; rc=$?
check "--help: exit 0, usage" '[ $rc = 0 ] && grep -q "usage: dustrim-sensitivity" "$T/h"'
echo "# tests/test_sensitivity_cli.sh: $n checks"
exit $fail
