#!/usr/bin/env bash
# dustrim-forest end to end on a small synthetic campaign: outputs, byte
# identity on 1 and 2 threads, and every input error (exit 2, one clear line,
# nothing left behind).
set -u
B=build/bin
T=$(mktemp -d /tmp/dustrim-test-forest-cli-XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0; fail=0
ok() { n=$((n+1)); echo "ok $n - $1"; }
no() { n=$((n+1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else no "$1"; fi; }

# Small grid for speed; the protocol is the same as in the pipeline.
SMALL=(--set grid.n_trees=15 --set grid.max_depth=0,6 --set grid.min_leaf=1 \
       --set grid.max_features=0 --set grid.folds=3)

$B/dustrim-synth-outcomes --set rows=700 -o "$T/outcomes.h5"
check "synthetic outcomes written" '[ -s "$T/outcomes.h5" ]'

OMP_NUM_THREADS=1 $B/dustrim-forest "${SMALL[@]}" --outcomes "$T/outcomes.h5" -o "$T/f1.h5" \
  --metrics "$T/m1.dat" --macros "$T/m1.tex" --export "$T/x.csv" > "$T/out1" 2> "$T/err1"
rc=$?
check "runs (exit 0)" '[ $rc = 0 ]'
check "forest.h5, metrics, macros and export written" \
  '[ -s "$T/f1.h5" ] && [ -s "$T/m1.dat" ] && [ -s "$T/m1.tex" ] && [ -s "$T/x.csv" ]'
check "macros define \\ForestAccuracy as a percentage" \
  'grep -Eq "^\\\\newcommand\{\\\\ForestAccuracy\}\{[0-9]+\.[0-9]\}$" "$T/m1.tex"'
mac() { sed -n "s/^\\\\newcommand{\\\\$1}{\\([0-9]*\\)}$/\\1/p" "$T/m1.tex"; }
gt=$(mac ForestGainTestRows); lt=$(mac ForestLossTestRows); ga=$(mac ForestGainRows); tt=$(mac ForestTestRows)
check "Table 2's test rows: \\ForestGainTestRows + \\ForestLossTestRows = \\ForestTestRows ($gt + $lt = $tt), below all rows ($ga)" \
  '[ -n "$gt" ] && [ -n "$lt" ] && [ $((gt + lt)) = "$tt" ] && [ "$gt" -lt "$ga" ]'
check "paper.tex's Table 2 'test rows' column uses the TestRows macros" \
  '[ "$(grep -c "& \\\\Forest[A-Za-z]*TestRows &" paper/paper.tex)" = 4 ]'
check "metrics table lists the five models" \
  '[ $(grep -cE "^(gain_loss accuracy|dmass_gain mae|dmass_loss mae|dthickness r2|dporosity r2) " "$T/m1.dat") = 5 ]'
check "importance block has one row per feature (10)" \
  '[ $(awk "/^# feature /{b=1;next} b&&NF==6" "$T/m1.dat" | wc -l) = 10 ]'
check "export has a header and one row per kept collision" \
  '[ $(grep -vc "^#" "$T/x.csv") = $(( $(grep -o "[0-9]* rows (" "$T/out1" | grep -o "^[0-9]*") + 1 )) ]'
check "synthetic input labelled in the table, the macros and forest.h5" \
  'head -1 "$T/m1.dat" | grep -q "^# SYNTHETIC DATA" && grep -q "ForestSynthetic}{1}" "$T/m1.tex" && grep -aq "dustrim-synth-outcomes from a made-up" "$T/f1.h5"'
check "no temporary files left" '[ -z "$(ls "$T" | grep "\.tmp")" ]'

OMP_NUM_THREADS=2 $B/dustrim-forest "${SMALL[@]}" --outcomes "$T/outcomes.h5" -o "$T/f2.h5" \
  --metrics "$T/m2.dat" --macros "$T/m2.tex" > /dev/null 2>&1
check "same seed on 1 and 2 threads: byte-identical forest.h5" 'cmp -s "$T/f1.h5" "$T/f2.h5"'
check "... and identical metrics and macros" \
  'cmp -s "$T/m1.dat" "$T/m2.dat" && cmp -s "$T/m1.tex" "$T/m2.tex"'
$B/dustrim-forest "${SMALL[@]}" --set seed=99 --outcomes "$T/outcomes.h5" -o "$T/f3.h5" > /dev/null 2>&1
check "another seed gives another file" '! cmp -s "$T/f1.h5" "$T/f3.h5"'

# Error paths: exit status 2 and the message.
expect2() { # what, message pattern, args...
  local what=$1 pat=$2; shift 2
  $B/dustrim-forest "$@" > "$T/o" 2> "$T/e"; local rc=$?
  if [ $rc = 2 ] && grep -q -- "$pat" "$T/e" && [ ! -e "$T/bad.h5" ] && ! compgen -G "$T/bad.h5.tmp*" >/dev/null; then
    ok "$what -> exit 2: $(head -1 "$T/e")"
  else
    no "$what (rc $rc, stderr: $(head -1 "$T/e"))"
  fi
}
printf '[grid]\nmax_depth = 0,x\n' > "$T/bad-grid.conf"
printf '[grid]\nfoo = 1\n' > "$T/bad-key.conf"
printf '[data]\nfeatures = porosity0,dmass\n' > "$T/bad-feat.conf"
expect2 "unknown config key" "bad-key.conf:2: grid.foo: unknown key" \
  --config "$T/bad-key.conf" --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "malformed grid list" "bad-grid.conf: grid.max_depth: '0,x' is not a comma list" \
  --config "$T/bad-grid.conf" --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "outcome column as a feature" "data.features: 'dmass' is not an input column" \
  --config "$T/bad-feat.conf" --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "--set out of range" "grid.folds: 1 is outside the allowed range" \
  --set grid.folds=1 --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "missing config file" "cannot open" \
  --config "$T/nope.conf" --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "missing outcomes file" "nope.h5: cannot read" --outcomes "$T/nope.h5" -o "$T/bad.h5"
expect2 "foreign outcomes file" "holds a 'dustrim-forest' file, expected 'dustrim-outcomes'" \
  --outcomes "$T/f1.h5" -o "$T/bad.h5"
echo "not hdf5" > "$T/text.h5"
expect2 "not an HDF5 file" "not an HDF5 file" --outcomes "$T/text.h5" -o "$T/bad.h5"
expect2 "too few rows for a model" "fewer than data.min_rows" "${SMALL[@]}" \
  --set data.min_rows=100000 --outcomes "$T/outcomes.h5" -o "$T/bad.h5"
expect2 "no -o" "are required" --outcomes "$T/outcomes.h5"
expect2 "unknown option" "--frobnicate: unknown option" --frobnicate
$B/dustrim-synth-outcomes --set rows=3 -o "$T/tiny.h5"
expect2 "three rows cannot be split and folded" "cannot" --outcomes "$T/tiny.h5" -o "$T/bad.h5"

$B/dustrim-forest --help > "$T/h"; rc=$?
check "--help exits 0 and shows the usage" '[ $rc = 0 ] && grep -q "usage: dustrim-forest" "$T/h"'
$B/dustrim-forest --config-doc > "$T/d"
check "--config-doc prints the key table" 'grep -q "grid.max_features" "$T/d"'
exit $fail
