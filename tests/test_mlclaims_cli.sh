#!/usr/bin/env bash
# dustrim-mlclaims end to end on a synthetic outcome table, its forests and a
# short growth run: the table and macros appear with every claim, a rerun is
# byte-identical, and bad inputs (a forest.h5 trained on another outcome
# table, a missing growth.h5, an unknown option) exit 2 with one line naming
# the problem and write nothing.
set -u
B=build/bin
tmp=$(mktemp -d /tmp/dustrim-mlclaims-cli.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }
C=pipeline/config/smoke

build/tests/test_grow --write-library "$tmp/proj.h5" > /dev/null
$B/dustrim-synth-outcomes --set rows=400 -o "$tmp/out.h5" 2> /dev/null &&
  $B/dustrim-synth-outcomes --set rows=400 --set seed=8 -o "$tmp/other.h5" 2> /dev/null
ok $? "two synthetic outcome tables"
$B/dustrim-forest --config $C/forest.conf --outcomes "$tmp/out.h5" -o "$tmp/forest.h5" \
  --metrics "$tmp/metrics.dat" > /dev/null 2>&1
ok $? "forests trained"
$B/dustrim-grow --config $C/grow.conf --projectiles "$tmp/proj.h5" --forest "$tmp/forest.h5" \
  -o "$tmp/growth.h5" --set run.realisations=2 --set run.collisions=60 --set dust.count=2000 \
  2> /dev/null
ok $? "growth runs"
run() { $B/dustrim-mlclaims --stats $C/stats.conf --outcomes "$1" --forest "$tmp/forest.h5" \
          --growth "$2" --table "$tmp/$3.dat" --macros "$tmp/$3.tex" 2> "$tmp/$3.err"; }

run "$tmp/out.h5" "$tmp/growth.h5" a
ok $? "runs"
rows=$(grep -vc '^#' "$tmp/a.dat")
ok $([ "$rows" = 13 ]; echo $?) "13 claims in the table ($rows)"
ok $(grep -q '^ForestAccuracy .* equal \(agrees\|disagrees\|untestable\) ' "$tmp/a.dat"; echo $?) \
  "ForestAccuracy has a verdict"
# the recomputed accuracy is the forest stage's own
acc=$(awk '$1 == "gain_loss" && $2 == "accuracy" {print $3}' "$tmp/metrics.dat")
ours=$(awk '$1 == "ForestAccuracy" {print $6}' "$tmp/a.dat")
ok $([ -n "$acc" ] && [ "$acc" = "$ours" ]; echo $?) "accuracy $ours = forest-metrics.dat's $acc"
ok $(grep -q '\\newcommand{\\MLClaimsTableRows}' "$tmp/a.tex" &&
     grep -q '\\newcommand{\\ClaimGrowthLowAlphaVerdict}' "$tmp/a.tex" &&
     grep -q '\\newcommand{\\MLClaimsAgree}' "$tmp/a.tex"; echo $?) "macros: verdicts, counts, table body"
run "$tmp/out.h5" "$tmp/growth.h5" b
ok $(cmp -s "$tmp/a.dat" "$tmp/b.dat" && cmp -s "$tmp/a.tex" "$tmp/b.tex"; echo $?) \
  "a rerun is byte-identical"

run "$tmp/other.h5" "$tmp/growth.h5" c
st=$?
ok $([ $st = 2 ] && [ "$(wc -l < "$tmp/c.err")" = 1 ] && grep -q 'forest.h5' "$tmp/c.err" &&
     [ ! -e "$tmp/c.dat" ] && [ ! -e "$tmp/c.tex" ]; echo $?) \
  "forest of another outcome table: exit 2, one line, nothing written ($(cat "$tmp/c.err"))"
run "$tmp/out.h5" "$tmp/none.h5" d
st=$?
ok $([ $st = 2 ] && grep -q 'none.h5' "$tmp/d.err" && [ ! -e "$tmp/d.dat" ]; echo $?) \
  "missing growth.h5: exit 2 naming it, nothing written"
$B/dustrim-mlclaims --bogus > /dev/null 2> "$tmp/e.err"
ok $([ $? = 2 ] && grep -q -- '--bogus' "$tmp/e.err"; echo $?) "unknown option: exit 2"
$B/dustrim-mlclaims --help > "$tmp/help" 2>&1
ok $([ $? = 0 ] && grep -q 'usage: dustrim-mlclaims' "$tmp/help"; echo $?) "--help"
echo "# tests/test_mlclaims_cli.sh: $n checks"
exit $fail
