#!/usr/bin/env bash
# dustrim-render / dustrim-export / dustrim-testscene from the command line:
# outputs appear, renders are byte-identical between runs and thread counts,
# and every bad input stops with exit 2, one line on stderr, and no PNG.
set -u
bin=build/bin
tmp=$(mktemp -d /tmp/dustrim-test-render-cli-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
n=0; fails=0
ok() { n=$((n+1)); echo "ok $n - $1"; }
bad() { n=$((n+1)); fails=$((fails+1)); echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
small=(--set render.width=48 --set render.height=40)

# expect_fail NAME PATTERN DIR CMD...: exit 2, one stderr line matching, no PNG/tmp in DIR
expect_fail() {
  local name=$1 pat=$2 dir=$3; shift 3
  "$@" > "$tmp/out" 2> "$tmp/err"; local st=$?
  local lines; lines=$(wc -l < "$tmp/err")
  local left; left=$(find "$dir" -name '*.png' -o -name '*.tmp*' 2>/dev/null | wc -l)
  if [ "$st" = 2 ] && [ "$lines" = 1 ] && grep -q -- "$pat" "$tmp/err" && [ "$left" = 0 ]; then
    ok "$name (exit 2: $(cat "$tmp/err"))"
  else
    bad "$name: exit $st, $lines lines, $left files left: $(head -c 300 "$tmp/err")"
  fi
}

$bin/dustrim-testscene --set testscene.n_pile=400 --set testscene.proj_monomers=30 \
  --set testscene.sequence=3 -o "$tmp/c.h5"
check "testscene writes a collision file" "[ -s $tmp/c.h5 ] && ! compgen -G '$tmp/c.h5.tmp*' >/dev/null"
check "testscene: schema dustrim-collision" "h5dump -a /schema $tmp/c.h5 | grep -q dustrim-collision"

mkdir -p "$tmp/a" "$tmp/b" "$tmp/c" "$tmp/e"
$bin/dustrim-render "${small[@]}" -o "$tmp/a" "$tmp/c.h5" 2> "$tmp/log"
check "render: 6 snapshot panels, 2 fate panels, panels.gp" \
  "[ \$(ls $tmp/a/panel-[a-f].png | wc -l) = 6 ] && [ -s $tmp/a/fate-a.png ] && [ -s $tmp/a/fate-b.png ] && [ -s $tmp/a/panels.gp ]"
check "panels.gp: pixel size = 2 x 70 um / 48 px" "grep -q '^um_per_px = 2.91667' $tmp/a/panels.gp"
# IHDR: width, height (big-endian 32 bit), bit depth 8, colour type 2 (RGB)
ihdr=$(od -An -tu1 -j16 -N10 "$tmp/a/panel-a.png" | tr -s ' ')
check "PNG is 48 x 40, 8-bit RGB (IHDR: $ihdr)" "[ '$ihdr' = ' 0 0 0 48 0 0 0 40 8 2' ]"
LP_NUM_THREADS=1 $bin/dustrim-render "${small[@]}" -o "$tmp/b" "$tmp/c.h5" 2> /dev/null
LP_NUM_THREADS=3 $bin/dustrim-render "${small[@]}" -o "$tmp/c" "$tmp/c.h5" 2> /dev/null
same=1
for f in "$tmp"/a/*.png; do
  cmp -s "$f" "$tmp/b/$(basename "$f")" && cmp -s "$f" "$tmp/c/$(basename "$f")" || same=0
done
check "PNGs byte-identical between runs and for LP_NUM_THREADS 1, 3, default" "[ $same = 1 ]"
check "side and top views differ" "! cmp -s $tmp/a/panel-a.png $tmp/a/panel-d.png"
# A colour set in a config file (issue 16: '#' started a comment, so no
# colour could be set in a file at all): quoted, it is applied.
mkdir -p "$tmp/col1" "$tmp/col2"
printf '[colours]\npile = "#c9b48f"  # the documented format, quoted\n' > "$tmp/col1.conf"
printf '[colours]\npile = "#ff0000"\n' > "$tmp/col2.conf"
$bin/dustrim-render --config "$tmp/col1.conf" "${small[@]}" -o "$tmp/col1" "$tmp/c.h5" 2> /dev/null
$bin/dustrim-render --config "$tmp/col2.conf" "${small[@]}" -o "$tmp/col2" "$tmp/c.h5" 2> /dev/null
check "a quoted colour in a config file is applied (two pile colours, two panels)" \
  "[ -s $tmp/col1/panel-a.png ] && [ -s $tmp/col2/panel-a.png ] && ! cmp -s $tmp/col1/panel-a.png $tmp/col2/panel-a.png"
check "first contact and end differ" "! cmp -s $tmp/a/panel-a.png $tmp/a/panel-c.png"

$bin/dustrim-render "${small[@]}" --sequence --set frames.sequence_prefix=seq_ -o "$tmp/e" "$tmp/c.h5" 2> /dev/null
check "sequence: 3 frames and frames.txt" "[ \$(ls $tmp/e/frame-*.png | wc -l) = 3 ] && [ \$(grep -c seq_ $tmp/e/frames.txt) = 3 ]"
check "--select (by ke) prints the collision's index" "[ \"\$($bin/dustrim-render --select $tmp/c.h5)\" = 0 ]"

# ---- error paths: exit 2, one line, no PNG
mkdir -p "$tmp/x"
expect_fail "missing collision file" "cannot read" "$tmp/x" $bin/dustrim-render -o "$tmp/x" "$tmp/nope.h5"
echo "not hdf5" > "$tmp/text.h5"
expect_fail "not an HDF5 file" "not an HDF5 file" "$tmp/x" $bin/dustrim-render -o "$tmp/x" "$tmp/text.h5"
$bin/dustrim-export -o "$tmp/exp" "$tmp/c.h5"
expect_fail "foreign dustrim file (an export)" "holds a 'dustrim-export' file, expected 'dustrim-collision'" \
  "$tmp/x" $bin/dustrim-render -o "$tmp/x" "$tmp/exp.h5"
printf '[render]\nwidht = 100\n' > "$tmp/bad.conf"
expect_fail "unknown config key" "bad.conf:2: render.widht: unknown key" "$tmp/x" \
  $bin/dustrim-render --config "$tmp/bad.conf" -o "$tmp/x" "$tmp/c.h5"
expect_fail "value out of range" "render.samples: 0 is outside the allowed range" "$tmp/x" \
  $bin/dustrim-render --set render.samples=0 -o "$tmp/x" "$tmp/c.h5"
expect_fail "too many samples for the driver" "render.samples: 64 exceeds the driver's maximum" "$tmp/x" \
  $bin/dustrim-render --set render.samples=64 -o "$tmp/x" "$tmp/c.h5"
expect_fail "unknown method" "'spheres' is not one of impostor|mesh" "$tmp/x" \
  $bin/dustrim-render --set render.method=spheres -o "$tmp/x" "$tmp/c.h5"
expect_fail "bad colour" "colours.lost: 'red' is not a #rrggbb colour" "$tmp/x" \
  $bin/dustrim-render --set colours.lost=red -o "$tmp/x" "$tmp/c.h5"
expect_fail "unknown snapshot frame" "frames.snapshots: no frame 'nope' in" "$tmp/x" \
  $bin/dustrim-render --set frames.snapshots=first_contact,mid,nope -o "$tmp/x" "$tmp/c.h5"
expect_fail "two snapshot frames only" "must name exactly 3 frames" "$tmp/x" \
  $bin/dustrim-render --set frames.snapshots=first_contact,mid -o "$tmp/x" "$tmp/c.h5"
expect_fail "unknown fate frame" "frames.fate_frame: no frame 'later'" "$tmp/x" \
  $bin/dustrim-render --set frames.fate_frame=later -o "$tmp/x" "$tmp/c.h5"
expect_fail "sequence prefix matching nothing" "frames.sequence_prefix: no frame" "$tmp/x" \
  $bin/dustrim-render --sequence --set frames.sequence_prefix=zzz -o "$tmp/x" "$tmp/c.h5"
expect_fail "output not a directory" "not a directory" "$tmp/x" \
  $bin/dustrim-render -o "$tmp/c.h5" "$tmp/c.h5"
expect_fail "unknown option" "unknown or extra argument '--frobnicate'" "$tmp/x" \
  $bin/dustrim-render --frobnicate
expect_fail "select: no such index" "select.index: no collision 7" "$tmp/x" \
  $bin/dustrim-render --set select.by=index --set select.index=7 --select "$tmp/c.h5"
expect_fail "export: unknown frame" "export.frame: no frame 'nope'" "$tmp/x" \
  $bin/dustrim-export --set export.frame=nope -o "$tmp/x/e" "$tmp/c.h5"
check "export: nothing written for the unknown frame" "[ ! -e $tmp/x/e.h5 ] && [ ! -e $tmp/x/e.dump ]"
expect_fail "testscene: r_max below r_min" "testscene.r_max: 1e-07 is below r_min" "$tmp/x" \
  $bin/dustrim-testscene --set testscene.r_max=1e-7 -o "$tmp/x/t.h5"
check "--help exits 0" "$bin/dustrim-render --help > /dev/null && $bin/dustrim-export --help > /dev/null && $bin/dustrim-testscene --help > /dev/null"

# ---- export: the three files, readable
check "export: h5, xdmf and dump beside each other" "[ -s $tmp/exp.h5 ] && [ -s $tmp/exp.xdmf ] && [ -s $tmp/exp.dump ]"
natoms=$(awk 'p {print; exit} /^ITEM: NUMBER OF ATOMS/ {p = 1}' "$tmp/exp.dump")
check "dump: 430 atoms, 430 rows" "[ '$natoms' = 430 ] && [ \$(awk 'p; /^ITEM: ATOMS/ {p = 1}' $tmp/exp.dump | wc -l) = 430 ]"
check "dump: ITEM: TIME first (the frame's time, s)" "[ \"\$(head -1 $tmp/exp.dump)\" = 'ITEM: TIME' ]"
check "xdmf references exp.h5 by relative name" "grep -q '>exp.h5:/grains/position<' $tmp/exp.xdmf"

echo "# $n checks, $fails failed"
[ "$fails" = 0 ]
