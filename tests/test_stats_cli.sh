#!/usr/bin/env bash
# dustrim-stats and dustrim-synth-shards from the command line: merging
# folders and files, the duplicate / conflict / gap report, determinism, the
# synthetic label, and every input error path (exit 2, one line, nothing
# written).
set -u
S=build/bin/dustrim-stats
G=build/bin/dustrim-synth-shards
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }
T=$(mktemp -d /tmp/dustrim-test-stats-cli-XXXXXX)
trap 'rm -rf "$T"' EXIT
key() { sed -n "s/^$1 = //p" "$2"; }

# Synthetic shards: A = 30 rows in 3 shards, B = the same seed in 1 shard
# (identical rows), C = another seed (conflicting rows).
$G --set synthetic.collisions=30 --set synthetic.shards=3 -o "$T/A" 2>"$T/err"; ok $? "synth-shards writes a folder"
[ -f "$T/A/shard-0.h5" ] && [ -f "$T/A/shard-2.h5" ] && [ ! -e "$T/A/shard-3.h5" ]; ok $? "three shard files"
$G --set synthetic.collisions=30 --set synthetic.shards=1 -o "$T/B" 2>/dev/null
$G --set synthetic.collisions=30 --set synthetic.shards=1 --set synthetic.seed=5 -o "$T/C" 2>/dev/null
h5dump -a /synthetic "$T/A/shard-0.h5" 2>/dev/null | grep -q SYNTHETIC; ok $? "shards carry the synthetic label"

# Whole folder.
mkdir -p "$T/o1"
$S -o "$T/o1/outcomes.h5" "$T/A" 2>"$T/err"; ok $? "merge a folder"
[ "$(key collisions "$T/o1/stats-summary.txt")" = 30 ] && [ "$(key duplicates "$T/o1/stats-summary.txt")" = 0 ] &&
  [ "$(key missing "$T/o1/stats-summary.txt")" = 0 ]; ok $? "30 collisions, no duplicates, none missing"
[ ! -s "$T/err" ]; ok $? "no notes for a clean merge"
[ "$(key synthetic "$T/o1/stats-summary.txt")" = yes ] && head -1 "$T/o1/tables/affected.dat" | grep -q '^# SYNTHETIC' &&
  h5dump -a /synthetic "$T/o1/outcomes.h5" 2>/dev/null | grep -q SYNTHETIC &&
  grep -q 'StatsSynthetic}{1}' "$T/o1/stats-macros.tex"; ok $? "synthetic label reaches outcomes.h5, tables, summary, macros"
rows=$(h5dump -d /collisions/index -H "$T/o1/outcomes.h5" | grep -o 'DATASPACE  SIMPLE { ( [0-9]*' | grep -o '[0-9]*$')
[ "$rows" = 30 ]; ok $? "outcomes.h5 holds 30 rows (got $rows)"
idx=$(h5dump -y -d /collisions/index "$T/o1/outcomes.h5" | sed -n '/^   DATA {/,/^   }/p' | tr -dc '0-9,\n' | tr ',' '\n' | grep -v '^$' | tr '\n' ' ')
[ "$idx" = "$(seq -s ' ' 0 29) " ]; ok $? "rows sorted by index 0..29"

# Same inputs again (files in another order): byte-identical outputs.
mkdir -p "$T/o2"
$S -o "$T/o2/outcomes.h5" "$T/A/shard-2.h5" "$T/A/shard-0.h5" "$T/A/shard-1.h5" 2>/dev/null
cmp -s "$T/o1/tables/affected.dat" "$T/o2/tables/affected.dat" &&
  cmp -s "$T/o1/stats-summary.txt" "$T/o2/stats-summary.txt"; ok $? "tables and summary independent of the input order"
h5dump -g /collisions "$T/o1/outcomes.h5" | tail -n +2 > "$T/d1"; h5dump -g /collisions "$T/o2/outcomes.h5" | tail -n +2 > "$T/d2"
[ -s "$T/d1" ] && diff -q "$T/d1" "$T/d2" >/dev/null; ok $? "outcomes.h5: the same rows"

# Duplicates (identical), conflicts, gaps.
mkdir -p "$T/o3"
$S -o "$T/o3/outcomes.h5" "$T/A" "$T/B" 2>"$T/err"; ok $? "merge with duplicates exits 0"
[ "$(key duplicates "$T/o3/stats-summary.txt")" = 30 ] && [ "$(key conflicts "$T/o3/stats-summary.txt")" = 0 ] &&
  [ "$(key collisions "$T/o3/stats-summary.txt")" = 30 ]; ok $? "30 identical duplicates dropped, 30 rows kept"
grep -q "note: 30 duplicate rows dropped (0 differ" "$T/err"; ok $? "duplicates reported on stderr"
$S --allow-mixed -o "$T/o3/outcomes.h5" "$T/A/shard-0.h5" "$T/C" 2>"$T/err"
[ "$(key conflicts "$T/o3/stats-summary.txt")" = 10 ] && grep -q "(10 differ" "$T/err"; ok $? "--allow-mixed: conflicting duplicates counted and reported"
$S -o "$T/o3/outcomes.h5" "$T/A/shard-0.h5" "$T/A/shard-2.h5" 2>"$T/err"
[ "$(key missing "$T/o3/stats-summary.txt")" = 10 ] && grep -q "note: 10 collision indices missing: 10-19" "$T/err"; ok $? "gap 10-19 reported"
$S --set merge.expected=40 -o "$T/o3/outcomes.h5" "$T/A" 2>"$T/err"
[ "$(key missing "$T/o3/stats-summary.txt")" = 10 ] && grep -q "missing: 30-39" "$T/err"; ok $? "merge.expected: the tail 30-39 missing"

# Error paths: exit 2, one line "dustrim-stats: ...", nothing written.
echo "not hdf5" > "$T/foreign.h5"
printf '[bins]\nke_bins = 9\nnope = 1\n' > "$T/bad.conf"
mkdir -p "$T/empty"
check_err() {  # want-substring, args...
  local want=$1; shift
  rm -rf "$T/x"; mkdir -p "$T/x"
  "$S" "$@" > "$T/out" 2> "$T/err"; local rc=$?
  local lines; lines=$(wc -l < "$T/err")
  if [ $rc = 2 ] && [ "$lines" = 1 ] && grep -q "^dustrim-stats: .*$want" "$T/err" &&
     [ -z "$(ls -A "$T/x")" ]; then ok 0 "error: $want"
  else ok 1 "error: $want (rc $rc, $lines lines: $(head -c 200 "$T/err"), wrote: $(ls "$T/x"))"; fi
}
check_err "cannot read" -o "$T/x/outcomes.h5" "$T/A/shard-0.h5" "$T/nothere.h5"
check_err "not an HDF5 file" -o "$T/x/outcomes.h5" "$T/foreign.h5"
check_err "holds a 'dustrim-outcomes' file, expected 'dustrim-shard'" -o "$T/x/outcomes.h5" "$T/o1/outcomes.h5"
check_err "no shard-\*.h5 files in this folder" -o "$T/x/outcomes.h5" "$T/empty"
check_err "no shard files or folders given" -o "$T/x/outcomes.h5"
check_err "output file required" "$T/A"
check_err "bins.nope: unknown" --set bins.nope=1 -o "$T/x/outcomes.h5" "$T/A"
check_err "bins.ke_bins: 0 is outside the allowed range" --set bins.ke_bins=0 -o "$T/x/outcomes.h5" "$T/A"
check_err "is not a finite number" --set bins.ke_min=abc -o "$T/x/outcomes.h5" "$T/A"
check_err "bins.ke_max: 1e-20 must exceed bins.ke_min" --set bins.ke_max=1e-20 -o "$T/x/outcomes.h5" "$T/A"
check_err "bad.conf:3: bins.nope: unknown key" --config "$T/bad.conf" -o "$T/x/outcomes.h5" "$T/A"
check_err "--frobnicate: unknown option" --frobnicate -o "$T/x/outcomes.h5" "$T/A"
check_err "-o: missing value" "$T/A" -o
# Foreign data (issue 16): a shard of another campaign is refused, naming
# both files and what differs; before, it was merged with exit 0.
check_err "C/shard-0.h5: from another campaign than .*A/shard-0.h5: its run seed differs (5, not 20261213)" \
  -o "$T/x/outcomes.h5" "$T/A/shard-0.h5" "$T/C"
check_err "C/shard-0.h5: from another campaign .*--allow-mixed" -o "$T/x/outcomes.h5" "$T/A" "$T/C"
$G --set synthetic.collisions=30 --set synthetic.shards=1 --set bins.ke_bins=7 -o "$T/E" 2>/dev/null
check_err "E/shard-0.h5: from another campaign than .*: its configuration .* differs" \
  -o "$T/x/outcomes.h5" "$T/A" "$T/E"
# the same seed and configuration with another shard count and size is one campaign
$G --set synthetic.collisions=40 --set synthetic.shards=2 -o "$T/F" 2>/dev/null
mkdir -p "$T/o4"
$S -o "$T/o4/outcomes.h5" "$T/A" "$T/F" 2>"$T/err"; ok $? "shards of one campaign cut and sized differently merge (exit 0)"

# synth-shards error path and the common options.
$G --set synthetic.shards=0 -o "$T/D" 2>"$T/err"; rc=$?
[ $rc = 2 ] && [ "$(wc -l < "$T/err")" = 1 ] && [ ! -e "$T/D" ]; ok $? "synth-shards: bad value -> exit 2, nothing written"
$S --help | grep -q '^usage: dustrim-stats' && $G --help | grep -q '^usage: dustrim-synth-shards'; ok $? "--help"
$S --config-doc | grep -q '`bins.ke_bins`'; ok $? "--config-doc prints the key table"
exit $fail
