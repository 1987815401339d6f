#!/usr/bin/env bash
# dustrim-pile end to end: outputs and their schema, byte-identical outputs
# for the same config and for 1 and 2 threads, prefix stability (pile k does
# not depend on how many piles follow), and every error path (exit status,
# one-line message naming the file or key, nothing left behind).
set -u
B=build/bin/dustrim-pile
T=$(mktemp -d /tmp/dustrim-pile-cli.XXXXXX)
trap 'rm -rf "$T"' EXIT
export DUSTRIM_GIT=test-pile-cli
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }

# A small library: thin piles, one per method, on a 25 um pile radius.
cat > "$T/small.conf" <<'EOF'
[geometry]
pile_radius = 25e-6
[grains]
r_max = 4e-6
[library]
count = 5
[bpd]
thickness_min = 12e-6
thickness_max = 20e-6
[bam1]
thickness_min = 12e-6
thickness_max = 20e-6
[bam2]
thickness_min = 12e-6
thickness_max = 20e-6
[aggregate]
thickness_min = 12e-6
thickness_max = 20e-6
[fluffy]
thickness_min = 20e-6
thickness_max = 30e-6
monomers = 32
[measure]
samples = 16384
EOF

$B --help > "$T/help" 2>&1; rc=$?
[ $rc = 0 ] && grep -q 'bam2' "$T/help" && grep -q -- '--config' "$T/help"
ok $? "--help exits 0 and lists options and methods"
$B --config-doc > "$T/doc"; grep -q '^## `pile.conf`' "$T/doc" && grep -q 'library.methods' "$T/doc"
ok $? "--config-doc prints the key table"

run() { OMP_NUM_THREADS=$1 $B --config "$T/small.conf" -o "$2.h5" --table "$2.dat" "${@:3}" 2> "$2.err"; }
run 1 "$T/a"; rc=$?
ok $rc "small library builds"
[ -f "$T/a.h5" ] && [ -f "$T/a.dat" ] && ! compgen -G "$T/a.h5.tmp*" >/dev/null && ! compgen -G "$T/a.dat.tmp*" >/dev/null
ok $? "writes piles.h5 and the table, no temporary files left"
h5dump -a /schema "$T/a.h5" 2>/dev/null | grep -q '"dustrim-piles"'
ok $? "schema attribute dustrim-piles"
np=$(h5dump -H -d /piles/porosity "$T/a.h5" | grep -o 'SIMPLE { ( [0-9]* )' | grep -o '[0-9]*')
ok $([ "$np" = 5 ]; echo $?) "5 piles in /piles (got $np)"
rows=$(grep -vc '^#' "$T/a.dat")
grep -q '^# columns: pile method_code method porosity\[1\] thickness\[um\]' "$T/a.dat"
ok $([ $? = 0 ] && [ "$rows" = 5 ]; echo $?) "table: header names columns with units, 5 rows"
awk '!/^#/ { if ($4 <= 0 || $4 >= 1 || $5 < $6) bad = 1 } END { exit bad }' "$T/a.dat"
ok $? "table: porosity in (0, 1), thickness reaches each target"
codes=$(h5dump -a /piles/method/codes "$T/a.h5" | grep -c '0 bpd, 1 bam1, 2 bam2, 3 aggregate, 4 fluffy')
ok $([ "$codes" = 1 ]; echo $?) "method codes attribute"

run 1 "$T/b"; cmp -s "$T/a.h5" "$T/b.h5" && cmp -s "$T/a.dat" "$T/b.dat"
ok $? "same config twice: byte-identical piles.h5 and table"
run 2 "$T/c"; cmp -s "$T/a.h5" "$T/c.h5" && cmp -s "$T/a.dat" "$T/c.dat"
ok $? "1 and 2 threads: byte-identical piles.h5 and table"

# Prefix stability: piles 0-2 of a 3-pile library equal those of the 5-pile one.
run 2 "$T/p" --set library.count=3
g=$(awk '!/^#/ && $1 < 3 { s += $8 } END { print s }' "$T/a.dat")
dump() {  # the values of the first $g rows of dataset $2 (full precision)
  h5dump -m '%.17g' -d "$2" -s "0${3:+,0}" -c "$g${3:+,3}" -y -w 0 "$1" |
    awk '/DATA \{/ { f = 1; next } f && /\}/ { exit } f'
}
same=0
for d in /grains/position /grains/radius /grains/mass; do
  if [ $d = /grains/position ]; then x=1; else x=; fi
  [ -n "$(dump "$T/a.h5" $d $x)" ] || same=1
  diff -q <(dump "$T/a.h5" $d $x) <(dump "$T/p.h5" $d $x) > /dev/null || same=1
done
diff -q <(grep -v '^#' "$T/a.dat" | head -3) <(grep -v '^#' "$T/p.dat") > /dev/null || same=1
ok $same "piles 0-2 identical in a 3-pile and a 5-pile library ($g grains)"

# Error paths: status, one line naming the file or key, no output left.
expect() {  # expect STATUS PATTERN DESCRIPTION -- args...
  local want=$1 pat=$2 what=$3; shift 4
  rm -f "$T/out.h5" "$T/out.h5.tmp" "$T/out.dat" "$T/out.dat.tmp"
  $B "$@" > /dev/null 2> "$T/err"; local rc=$?
  local lines; lines=$(grep -v ': piles: ' "$T/err" | wc -l)
  local left; left=$(ls "$T"/out.* 2>/dev/null | wc -l)
  if [ $rc = "$want" ] && [ "$lines" = 1 ] && grep -q -- "$pat" "$T/err" && [ "$left" = 0 ]; then
    ok 0 "$what: exit $want, '$(grep -v ': piles: ' "$T/err")'"
  else
    ok 1 "$what: exit $rc (want $want), $lines lines, $left files left: $(cat "$T/err")"
  fi
}
printf '[library]\ncount = 2\nfoo = 1\n' > "$T/unknown.conf"
expect 2 "unknown.conf:3: library.foo" "unknown key" -- --config "$T/unknown.conf" -o "$T/out.h5"
printf '[library]\ncount = many\n' > "$T/bad.conf"
expect 2 "bad.conf:2: library.count" "malformed value" -- --config "$T/bad.conf" -o "$T/out.h5"
printf '[grains]\nslope = 9\n' > "$T/range.conf"
expect 2 "range.conf:2: grains.slope" "value out of range" -- --config "$T/range.conf" -o "$T/out.h5"
printf '[library]\nmethods = bpd, bam3\n' > "$T/meth.conf"
expect 2 "meth.conf: library.methods: unknown method 'bam3'" "unknown method" -- \
  --config "$T/meth.conf" -o "$T/out.h5"
expect 2 "bam1.thickness_min" "thickness_min above thickness_max" -- --config "$T/small.conf" \
  --set bam1.thickness_min=30e-6 -o "$T/out.h5"
expect 2 "grains.r_min" "r_min above r_max" -- --config "$T/small.conf" --set grains.r_min=5e-6 \
  -o "$T/out.h5"
expect 2 "library.nope" "unknown --set key" -- --config "$T/small.conf" --set library.nope=1 \
  -o "$T/out.h5"
expect 2 "$T/missing.conf" "missing config file" -- --config "$T/missing.conf" -o "$T/out.h5"
expect 2 "$T/no/such/dir/out.h5" "unwritable output" -- --config "$T/small.conf" \
  -o "$T/no/such/dir/out.h5"
expect 2 "$T/no/such/dir/t.dat" "unwritable table" -- --config "$T/small.conf" -o "$T/out.h5" \
  --table "$T/no/such/dir/t.dat"
expect 2 "no output file" "missing -o" -- --config "$T/small.conf"
expect 2 "unknown option" "unknown option" -- --frobnicate -o "$T/out.h5"
expect 1 "pile 0 (bpd.*max_grains" "runtime failure (grain limit)" -- --config "$T/small.conf" \
  --set limits.max_grains=20 -o "$T/out.h5" --table "$T/out.dat"
# Seating (--seat-config, docs/piles.md "Seating"): a bam2 pile whose
# seating used to detach a grain (the old grain-by-grain seating kept a grain
# that could not be seated near its library position there, while its
# supports had sunk by more than 10 delta_eq, and opened its contacts):
# every grain stays linked to the surface, every contact closed.
printf '[library]\ncount = 1\nmethods = bam2\n[bam2]\nthickness_min = 20e-6\nthickness_max = 20e-6\n[measure]\nsamples = 4096\n' > "$T/bam2.conf"
OMP_NUM_THREADS=1 $B --config "$T/bam2.conf" -o "$T/s.h5" --table "$T/s.dat" \
  --seat-config pipeline/config/default/collide.conf 2> "$T/s.err"; rc=$?
row=$(grep -v '^#' "$T/s.dat")
set -- $row
ok $([ $rc = 0 ] && [ "${16}" = 0 ] && [ "${17}" = 0 ] && [ "${18}" = 0 ] && [ "${12}" -gt 7000 ]; echo $?) \
  "seated bam2 pile: every grain linked, no contact open (exit $rc; ${12} contacts, open ${16}, unlinked ${17} / ${18}, ${14} sweeps, residual ${15})"
grep -q 'seat_residual\[1\] seat_open\[1\] unlinked_library\[1\] unlinked_seated\[1\]' "$T/s.dat"
ok $? "table: the seating columns named"
printf '[model]\nlaw = jkr\n' > "$T/jkr.conf"
expect 2 "pile.seat: needs law paper" "seating with a law without delta_eq" -- --config "$T/bam2.conf" \
  -o "$T/out.h5" --table "$T/out.dat" --seat-config "$T/jkr.conf"
expect 2 "$T/nope.conf" "missing seat config" -- --config "$T/bam2.conf" -o "$T/out.h5" \
  --seat-config "$T/nope.conf"
exit $fail
