#!/usr/bin/env bash
# dustrim-grow end to end on a small projectile library written by
# build/tests/test_grow: outputs and tables appear, the same seed gives a
# byte-identical growth.h5 on 1 and 2 threads, another seed does not, and
# every bad input exits 2 with one line naming the problem and writes nothing.
set -u
bin=build/bin/dustrim-grow
tmp=$(mktemp -d /tmp/dustrim-grow-cli.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }

build/tests/test_grow --write-library "$tmp/proj.h5" > /dev/null
ok $? "test library written"
small=(--set run.alphas=1e-6,1e-3,1e-1 --set run.realisations=3 --set run.collisions=150
       --set dust.count=2000)

OMP_NUM_THREADS=1 $bin --projectiles "$tmp/proj.h5" -o "$tmp/g1.h5" --tables "$tmp/t1" \
  --predictor constant "${small[@]}" 2> "$tmp/err"
ok $? "runs with --predictor constant"
ok $([ -s "$tmp/g1.h5" ] && ! compgen -G "$tmp/g1.h5.tmp*" >/dev/null; echo $?) "growth.h5 written, no .tmp left"
for t in mass rate velocity time; do
  ok $([ -s "$tmp/t1/growth-$t.dat" ] && ! compgen -G "$tmp/t1/growth-$t.dat.tmp*" >/dev/null; echo $?) "table growth-$t.dat"
done
# The mass table: collision 150 of the constant +1 ng predictor holds 150 ng for every alpha.
line=$(awk '$1 == 150' "$tmp/t1/growth-mass.dat")
ok $(echo "$line" | awk '{exit !($2 == 150 && $4 == 150 && $6 == 150 && $3 == 0)}'; echo $?) \
  "mass table: 150 ng after 150 collisions ($line)"
ok $(h5dump -a /schema "$tmp/g1.h5" 2>/dev/null | grep -q dustrim-growth; echo $?) "schema dustrim-growth"
ok $(h5dump -H "$tmp/g1.h5" 2>/dev/null | grep -c 'DATASET "/series\|DATASET "' | awk '{exit !($1 >= 20)}'; echo $?) \
  "series and run datasets present"
rows=$(h5dump -d /series/collision -H "$tmp/g1.h5" 2>/dev/null | grep -o 'DATASPACE  SIMPLE { ( [0-9]*' | grep -o '[0-9]*$')
ok $([ "$rows" = 1350 ]; echo $?) "3 alphas x 3 realisations x 150 collisions = $rows rows"

OMP_NUM_THREADS=2 $bin --projectiles "$tmp/proj.h5" -o "$tmp/g2.h5" --predictor constant \
  "${small[@]}" 2> /dev/null
ok $(cmp -s "$tmp/g1.h5" "$tmp/g2.h5"; echo $?) "same seed: byte-identical on 1 and 2 threads"
OMP_NUM_THREADS=2 $bin --projectiles "$tmp/proj.h5" -o "$tmp/g3.h5" --predictor constant \
  "${small[@]}" --set run.seed=2 2> /dev/null
ok $(! cmp -s "$tmp/g1.h5" "$tmp/g3.h5"; echo $?) "another seed: another file"

# Error paths: exit 2, one line "dustrim-grow: ...", nothing written.
bad() {  # want-substring, args...
  local want="$1"; shift
  rm -f "$tmp/bad.h5" "$tmp/bad.h5.tmp"
  $bin "$@" > /dev/null 2> "$tmp/err"
  local st=$? lines; lines=$(wc -l < "$tmp/err")
  local ok_=1
  [ $st = 2 ] && [ "$lines" = 1 ] && grep -q "^dustrim-grow: .*$want" "$tmp/err" &&
    [ ! -e "$tmp/bad.h5" ] && ! compgen -G "$tmp/bad.h5.tmp*" >/dev/null && ok_=0
  ok $ok_ "bad input -> exit 2 ($st): $(head -c 150 "$tmp/err")"
}
P=(--projectiles "$tmp/proj.h5" -o "$tmp/bad.h5")
bad "nokey: unknown" "${P[@]}" --set nokey=1
bad "dust.count: 0 is outside" "${P[@]}" --set dust.count=0
bad "run.alphas: 'abc' is not a number" "${P[@]}" --set run.alphas=1e-6,abc
bad "turb.velocity: 'fast' is not one of" "${P[@]}" --set turb.velocity=fast
bad "predictor.name: 'oracle' is not one of constant" "${P[@]}" --predictor oracle
bad "cannot read" --projectiles "$tmp/nope.h5" -o "$tmp/bad.h5"
echo "not hdf5" > "$tmp/junk.h5"
bad "not an HDF5 file" --projectiles "$tmp/junk.h5" -o "$tmp/bad.h5"
bad "holds a 'dustrim-growth' file" --projectiles "$tmp/g1.h5" -o "$tmp/bad.h5"
bad "cannot open" "${P[@]}" --config "$tmp/none.conf"
printf '[run]\nrealisations = 2\n[dust]\nslope = many\n' > "$tmp/bad.conf"
bad "bad.conf:4: dust.slope" "${P[@]}" --config "$tmp/bad.conf"
bad "required" -o "$tmp/bad.h5"
bad "unknown option" "${P[@]}" --frobnicate

$bin --help | grep -q -- "--projectiles"; ok $? "--help"
$bin --config-doc | grep -q '`run.alphas`'; ok $? "--config-doc lists the keys"
# A small forest trained on a synthetic outcome table drives the run configs.
build/bin/dustrim-synth-outcomes --set rows=400 -o "$tmp/out.h5" 2> /dev/null
build/bin/dustrim-forest --config pipeline/config/smoke/forest.conf --outcomes "$tmp/out.h5" \
  -o "$tmp/forest.h5" 2> /dev/null
ok $? "a small forest for the predictor"
bad "needs --forest" "${P[@]}" --predictor forest
for r in default smoke paper; do
  $bin --config pipeline/config/$r/grow.conf --projectiles "$tmp/proj.h5" -o "$tmp/c.h5" \
    --forest "$tmp/forest.h5" \
    --set run.collisions=5 --set run.realisations=1 --set dust.count=100 2> "$tmp/err"
  ok $? "pipeline/config/$r/grow.conf loads and runs"
done
exit $fail
