#!/usr/bin/env bash
# dustrim-agg end to end at smoke size: outputs, reproducibility (byte-identical
# for the same config and any thread count; existing projectiles unchanged when
# more are added) and every error path (exit status, one-line message naming
# file and key, nothing left behind).
set -u
P=build/bin/dustrim-agg
SMOKE=pipeline/config/smoke/agg.conf
T=$(mktemp -d /tmp/dustrim-test-agg-XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0; fail=0
ok() { n=$((n+1)); echo "ok $n - $1"; }
no() { n=$((n+1)); fail=$((fail+1)); echo "not ok $n - $1"; }
check() { if eval "$1"; then ok "$2"; else no "$2"; fi; }

# expect_fail STATUS PATTERN WHAT -- ARGS...: exit status, one line on stderr
# starting "dustrim-agg: " and matching PATTERN, and no output files in $T/out.
expect_fail() {
  local want=$1 pat=$2 what=$3; shift 4
  rm -rf "$T/out"; mkdir -p "$T/out"
  "$P" "$@" > "$T/stdout" 2> "$T/stderr"; local st=$?
  local lines; lines=$(wc -l < "$T/stderr")
  local left; left=$(find "$T/out" -type f | wc -l)
  if [ "$st" = "$want" ] && [ "$lines" = 1 ] && grep -q "^dustrim-agg: " "$T/stderr" &&
     grep -qE -- "$pat" "$T/stderr" && [ "$left" = 0 ]; then
    ok "$what: exit $want: $(cat "$T/stderr")"
  else
    no "$what: exit $st (want $want), $lines line(s), $left file(s) left: $(head -3 "$T/stderr")"
  fi
}

# --- help, config-doc ---------------------------------------------------------
check '"$P" --help | grep -q "^usage: dustrim-agg"' "--help prints the usage, exit 0"
check '"$P" --config-doc | grep -q "rsigma.orientations"' "--config-doc lists the keys"

# --- a smoke build ------------------------------------------------------------
mkdir -p "$T/a"
check '"$P" --config $SMOKE -o "$T/a/projectiles.h5" 2> "$T/log"' "smoke library builds"
check '[ -f "$T/a/projectiles.h5" ] && [ -f "$T/a/tables/projectiles.dat" ]' \
  "writes projectiles.h5 and tables/projectiles.dat next to it"
check '[ -z "$(find "$T/a" -name "*.tmp*")" ]' "no temporary files left"
check 'grep -q "projectiles: 12/12 (100%)" "$T/log"' "progress line reaches 12/12"
check 'h5dump -a /schema "$T/a/projectiles.h5" | grep -q "dustrim-projectiles"' "schema attribute"
check 'h5dump -a /projectiles/r_sigma/units "$T/a/projectiles.h5" | grep -q "\"m\""' \
  "r_sigma carries units m"
rows=$(grep -vc '^#' "$T/a/tables/projectiles.dat")
check '[ "$rows" = 12 ]' "table has one row per projectile ($rows)"
check 'grep -q "^# index kind kind_name n_monomers mass r_sigma r_gyration" "$T/a/tables/projectiles.dat" &&
       grep -q "^# 1 1 - 1 kg m m" "$T/a/tables/projectiles.dat"' "table header names columns and units"
# the smallest monomer (0.5 um) has R_sigma = 0.5 um
check 'awk '"'"'!/^#/ && $2 == 0 && $4 == 1 { if ($6 < 4.99999e-07 || $6 > 5.00001e-07) bad = 1; seen = 1; exit }
       END { exit !(seen && !bad) }'"'"' "$T/a/tables/projectiles.dat"' "first monomer: R_sigma = 0.5 um"
check 'awk '"'"'!/^#/ { if ($2 > 0 && $4 < 2) bad = 1; if ($6 <= 0 || $5 <= 0) bad = 1 } END { exit bad }'"'"' \
       "$T/a/tables/projectiles.dat"' "aggregates have >= 2 monomers, positive mass and R_sigma"

# --- reproducibility ----------------------------------------------------------
mkdir -p "$T/b" "$T/c"
OMP_NUM_THREADS=1 "$P" --config $SMOKE -o "$T/b/projectiles.h5" 2> /dev/null
OMP_NUM_THREADS=2 "$P" --config $SMOKE -o "$T/c/projectiles.h5" 2> /dev/null
check 'cmp -s "$T/a/projectiles.h5" "$T/b/projectiles.h5" && cmp -s "$T/b/projectiles.h5" "$T/c/projectiles.h5"' \
  "same config: byte-identical projectiles.h5 (1 and 2 threads)"
check 'cmp -s "$T/a/tables/projectiles.dat" "$T/c/tables/projectiles.dat"' "same config: identical table"
mkdir -p "$T/d"
"$P" --config $SMOKE --set bcca.count=6 --set monomer.count=5 -o "$T/d/projectiles.h5" 2> /dev/null
# every projectile of the small library appears unchanged (kind, count, mass,
# R_sigma, R_g to 10 digits, and its stream seed) in the larger one
strip() { grep -v '^#' "$1" | cut -d' ' -f2-; }
check '[ -z "$(comm -23 <(strip "$T/a/tables/projectiles.dat" | sort) <(strip "$T/d/tables/projectiles.dat" | sort))" ]' \
  "adding projectiles leaves the existing ones unchanged"
seeds() { h5dump -d /projectiles/seed -y -w 0 "$1" | sed -n '/DATA {/,/}/p' | tr -d ' ,' | grep -E '^-?[0-9]+$' | sort; }
check '[ -z "$(comm -23 <(seeds "$T/a/projectiles.h5") <(seeds "$T/d/projectiles.h5"))" ]' \
  "... and keeps their stream seeds"
check '[ "$(grep -vc "^#" "$T/d/tables/projectiles.dat")" = 17 ]' "the larger library has 17 rows"
check '! cmp -s "$T/a/projectiles.h5" "$T/d/projectiles.h5"' "a different config gives a different file"

# --- error paths --------------------------------------------------------------
bad() { printf '%s\n' "$2" > "$T/$1.conf"; echo "$T/$1.conf"; }
f=$(bad unknown $'seed = 1\n[bpca]\nfoo = 3')
expect_fail 2 "unknown\.conf:3: bpca\.foo: unknown key" "unknown key" -- --config "$f" -o "$T/out/p.h5"
f=$(bad badval $'[rsigma]\norientations = many')
expect_fail 2 "badval\.conf:2: rsigma\.orientations: .*not an integer" "malformed value" -- --config "$f" -o "$T/out/p.h5"
f=$(bad range $'[rsigma]\norientations = 0')
expect_fail 2 "range\.conf:2: rsigma\.orientations: .*outside" "value out of range" -- --config "$f" -o "$T/out/p.h5"
f=$(bad choice $'[rsigma]\nmethod = raster')
expect_fail 2 "choice\.conf:2: rsigma\.method: .*not one of" "unknown method" -- --config "$f" -o "$T/out/p.h5"
f=$(bad dup $'[bcca]\ncount = 3\ncount = 4')
expect_fail 2 "dup\.conf:3: bcca\.count: duplicate" "duplicate key" -- --config "$f" -o "$T/out/p.h5"
f=$(bad order $'[bpca]\nn_min = 50\nn_max = 10')
expect_fail 2 "order\.conf: bpca\.n_min: .*larger than bpca\.n_max" "n_min > n_max" -- --config "$f" -o "$T/out/p.h5"
f=$(bad radii $'[size]\nr_min = 5e-6\nr_max = 1e-6')
expect_fail 2 "radii\.conf: size\.r_min: .*larger" "r_min > r_max" -- --config "$f" -o "$T/out/p.h5"
f=$(bad empty $'[monomer]\ncount = 0\n[bpca]\ncount = 0\n[bcca]\ncount = 0\n[compact]\ncount = 0')
expect_fail 2 "empty\.conf: .*empty" "empty library" -- --config "$f" -o "$T/out/p.h5"
expect_fail 2 "nonexistent\.conf: cannot open" "missing config file" -- --config "$T/nonexistent.conf" -o "$T/out/p.h5"
expect_fail 2 "bcca\.bogus: unknown" "--set of an unknown key" -- --config $SMOKE --set bcca.bogus=1 -o "$T/out/p.h5"
expect_fail 2 "rsigma\.orientations: .*outside" "--set out of range" -- --config $SMOKE --set rsigma.orientations=-1 -o "$T/out/p.h5"
expect_fail 2 "-o OUT.h5: missing" "missing -o" -- --config $SMOKE
expect_fail 2 "--frobnicate: unknown option" "unknown option" -- --frobnicate
expect_fail 1 "no/such/dir/p\.h5: cannot write into folder" "unwritable output" -- --config $SMOKE -o "$T/no/such/dir/p.h5" --table "$T/out/t.dat"
expect_fail 1 "no/such/dir/t\.dat: cannot write into folder" "unwritable table" -- --config $SMOKE -o "$T/out/p.h5" --table "$T/no/such/dir/t.dat"
expect_fail 1 "cannot create folder" "no folder for the default table" -- --config $SMOKE -o "$T/no/such/p.h5"

# a failure after the build (the output name is taken by a folder): exit 2
# (the user's to fix, src/core/ofile.h), the last line names the file, and
# neither the table nor a temporary is left
rm -rf "$T/out"; mkdir -p "$T/out/taken.h5"
"$P" --config $SMOKE -o "$T/out/taken.h5" --table "$T/out/t.dat" 2> "$T/stderr"; st=$?
check '[ "$st" = 2 ] && tail -1 "$T/stderr" | grep -q "^dustrim-agg: .*taken\.h5: is a folder" &&
       [ "$(find "$T/out" -type f | wc -l)" = 0 ]' \
  "late write failure: exit 2, message names the file, nothing left ($(tail -1 "$T/stderr"))"

echo "# test_agg_cli.sh: $n checks, $fail failed"
[ "$fail" = 0 ]
