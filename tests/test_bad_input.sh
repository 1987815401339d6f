#!/usr/bin/env bash
# The bad-input suite (issue 16, "nothing silently wrong"): every program
# given broken configs, damaged or foreign data, and a hostile filesystem.
# Each case asserts three things:
#   1. the exit status (2 for everything the user can fix: bad input, a full
#      disk, a read-only folder; docs/pipeline.md);
#   2. that the last line of stderr is "dustrim-<prog>: ..." and names the
#      file, key or dataset (and row) at fault (an extended regex);
#   3. that nothing is left in the case's output folder: no output, no
#      temporary (.tmp-XXXXXX), no lock file (empty folders a program made
#      do not count).
# Valid inputs are made once at the start from small configs (seconds);
# tests/h5edit damages copies of them.  Cases that need root (a tmpfs for a
# full disk, a read-only mount) are skipped, and say so, without it.
set -u
cd "$(dirname "$0")/.."
B=build/bin
ED=build/tests/h5edit
SM=pipeline/config/smoke
T=$(mktemp -d /tmp/dustrim-bad-input.XXXXXX)
MOUNTS=()
cleanup() {
  for m in "${MOUNTS[@]}"; do umount "$m" 2>/dev/null; done
  rm -rf "$T"
}
trap cleanup EXIT
IN=$T/in OUT=$T/out
mkdir -p "$IN" "$OUT"
export DUSTRIM_GIT=test-bad-input OMP_NUM_THREADS=1
n=0; fail=0; skipped=0
ok() { n=$((n+1)); echo "ok $n - $1"; }
bad() { n=$((n+1)); echo "not ok $n - $1"; fail=1; }

# expect STATUS REGEX NAME -- COMMAND...: run COMMAND in an empty $OUT.
expect() {
  local want=$1 re=$2 name=$3; shift 3; [ "$1" = -- ] && shift
  rm -rf "$OUT"; mkdir -p "$OUT"
  "$@" > "$T/stdout" 2> "$T/stderr"; local rc=$?
  local last; last=$(tail -n 1 "$T/stderr")
  local left; left=$(find "$OUT" -mindepth 1 ! -type d)
  if [ "$rc" = "$want" ] && [[ "$last" =~ ^dustrim-[a-z-]+:\  ]] && grep -qE -- "$re" <<< "$last" &&
     [ -z "$left" ]; then
    ok "$name: exit $rc: ${last:0:160}"
  else
    bad "$name: exit $rc (want $want), last line '${last:0:300}' (want /$re/), left: '$left'"
  fi
}
skip() { n=$((n+1)); skipped=$((skipped+1)); echo "ok $n - # SKIP $1"; }

# --- valid inputs --------------------------------------------------------
cp tests/data/small-piles.conf "$IN/pile.conf"
$B/dustrim-pile --config "$IN/pile.conf" -o "$IN/piles.h5" --table "$IN/piles.dat" 2> /dev/null
$B/dustrim-agg --config $SM/agg.conf -o "$IN/proj.h5" --table "$IN/proj.dat" 2> /dev/null
$B/dustrim-synth-shards --set synthetic.collisions=30 --set synthetic.shards=3 -o "$IN/shards" 2> /dev/null
$B/dustrim-synth-shards --set synthetic.collisions=30 --set synthetic.shards=1 --set synthetic.seed=5 \
  -o "$IN/other" 2> /dev/null
mkdir -p "$IN/stats"
$B/dustrim-stats -o "$IN/stats/outcomes.h5" "$IN/shards" 2> /dev/null
$B/dustrim-testscene --config $SM/testscene.conf -o "$IN/c.h5" > /dev/null 2>&1
for f in piles.h5 proj.h5 shards/shard-0.h5 stats/outcomes.h5 c.h5; do
  if [ -s "$IN/$f" ]; then ok "valid input $f made"; else bad "valid input $f made"; fi
done
# damaged copy of a valid input: dmg NAME SOURCE h5edit-args... (FILE is the copy)
dmg() { local name=$1 src=$2; shift 2; cp "$IN/$src" "$IN/$name"; $ED "$1" "$IN/$name" "${@:2}"; }
# shards run here without the campaign's plan: collision i in shard i mod shards
CAMP=(--config $SM/collide.conf --campaign $SM/campaign.conf --set campaign.balance=interleave)
camp() { $B/dustrim-campaign "${CAMP[@]}" --piles "$1" --projectiles "$2" --shard 0 -o "$OUT/shard-0.h5"; }

# --- configuration files -------------------------------------------------
printf '[library]\ncount = \001\002\377\n' > "$IN/garbage.conf"
printf '[library]\ncou\000nt = 3\n' > "$IN/nul.conf"
printf '[bins]\nnope = 1\n' > "$IN/unknown-key.conf"
printf '[nosuch]\nx = 1\n' > "$IN/unknown-section.conf"
printf '[campaign]\nseed = 1\nseed = 2\n' > "$IN/dup.conf"
printf '[colours]\npile = #c9b48f\n' > "$IN/colour.conf"
printf '[colours]\npile = "#c9b48f\n' > "$IN/quote.conf"
printf '[colours]\npile = "#c9" b4\n' > "$IN/after-quote.conf"
printf '[data]\ntest_fraction = abc\n' > "$IN/nan-number.conf"
printf '[run]\nrealisations = -4\n' > "$IN/range.conf"
printf '[bins\nke_bins = 3\n' > "$IN/header.conf"
printf '[bins]\nke_bins 3\n' > "$IN/noeq.conf"
{ printf '[bins]\n# '; head -c 1500 /dev/zero | tr '\0' x; printf '\n'; } > "$IN/long.conf"
printf '\xef\xbb\xbf[bins]\nnope = 1\n' > "$IN/bom.conf"
mkdir -p "$IN/conf-dir.conf"
printf '[colours]\npile = "#c9b48f"  # quoted: fine\n' > "$IN/colour-ok.conf"

expect 2 'nothere\.conf: cannot open' "agg: missing config file" -- \
  $B/dustrim-agg --config "$IN/nothere.conf" -o "$OUT/p.h5"
expect 2 'conf-dir\.conf: is a folder, not a config file' "agg: config is a folder" -- \
  $B/dustrim-agg --config "$IN/conf-dir.conf" -o "$OUT/p.h5"
expect 2 'garbage\.conf:2: a control character \(byte 0x01\) at column 9: not a text file' \
  "pile: binary garbage in the config" -- $B/dustrim-pile --config "$IN/garbage.conf" -o "$OUT/p.h5"
expect 2 'nul\.conf:2: a NUL byte \(byte 0x00\) at column 4' "pile: a NUL byte in the config" -- \
  $B/dustrim-pile --config "$IN/nul.conf" -o "$OUT/p.h5"
expect 2 'unknown-key\.conf:2: bins\.nope: unknown key' "stats: unknown key" -- \
  $B/dustrim-stats --config "$IN/unknown-key.conf" -o "$OUT/o.h5" "$IN/shards"
expect 2 'unknown-section\.conf:1: \[nosuch\]: unknown section' "forest: unknown section" -- \
  $B/dustrim-forest --config "$IN/unknown-section.conf" --outcomes "$IN/stats/outcomes.h5" -o "$OUT/f.h5"
expect 2 'dup\.conf:3: campaign\.seed: duplicate key' "campaign: duplicate key" -- \
  $B/dustrim-campaign --config $SM/collide.conf --campaign "$IN/dup.conf" --piles "$IN/piles.h5" \
    --projectiles "$IN/proj.h5" --shard 0 -o "$OUT/s.h5"
expect 2 'colour\.conf:2: colours\.pile: empty value .*double quotes: pile = "#c9b48f"' \
  "render: an unquoted '#' colour says how to quote it" -- \
  $B/dustrim-render --config "$IN/colour.conf" -o "$OUT" "$IN/c.h5"
expect 2 'quote\.conf:2: colours\.pile: unterminated quote' "render: unterminated quote" -- \
  $B/dustrim-render --config "$IN/quote.conf" -o "$OUT" "$IN/c.h5"
expect 2 'after-quote\.conf:2: colours\.pile: text after the closing quote' \
  "render: text after a closing quote" -- $B/dustrim-render --config "$IN/after-quote.conf" -o "$OUT" "$IN/c.h5"
expect 2 'nan-number\.conf:2: data\.test_fraction: .*abc' "forest: a malformed number" -- \
  $B/dustrim-forest --config "$IN/nan-number.conf" --outcomes "$IN/stats/outcomes.h5" -o "$OUT/f.h5"
expect 2 'range\.conf:2: run\.realisations: .*outside' "grow: a value out of range" -- \
  $B/dustrim-grow --config "$IN/range.conf" --projectiles "$IN/proj.h5" -o "$OUT/g.h5"
expect 2 'header\.conf:1: malformed section header' "stats: malformed section header" -- \
  $B/dustrim-stats --config "$IN/header.conf" -o "$OUT/o.h5" "$IN/shards"
expect 2 "noeq\.conf:2: 'ke_bins 3': expected 'key = value'" "stats: a line without '='" -- \
  $B/dustrim-stats --config "$IN/noeq.conf" -o "$OUT/o.h5" "$IN/shards"
expect 2 'long\.conf:2: line longer than' "stats: an overlong line" -- \
  $B/dustrim-stats --config "$IN/long.conf" -o "$OUT/o.h5" "$IN/shards"
expect 2 'bom\.conf:2: bins\.nope: unknown key' "stats: a UTF-8 BOM is skipped (the error is the key, line 2)" -- \
  $B/dustrim-stats --config "$IN/bom.conf" -o "$OUT/o.h5" "$IN/shards"
expect 2 'bins\.nope: unknown' "stats: --set of an unknown key" -- \
  $B/dustrim-stats --set bins.nope=1 -o "$OUT/o.h5" "$IN/shards"
expect 2 'model\.frobnicate|frobnicate: unknown' "collide: --set of an unknown key" -- \
  $B/dustrim-collide --piles "$IN/piles.h5" --pile 0 --projectiles "$IN/proj.h5" --projectile 0 \
    --speed 1 --angle 0 --seed 1 --set model.frobnicate=1 -o "$OUT/c.h5"
expect 2 '--piles is required|--piles' "tradeoff: a required option missing" -- \
  $B/dustrim-tradeoff --config $SM/tradeoff.conf --collide $SM/collide.conf --campaign $SM/campaign.conf \
    --projectiles "$IN/proj.h5" -o "$OUT/t.h5"
expect 2 '--piles is required|--piles' "sensitivity: a required option missing" -- \
  $B/dustrim-sensitivity --config $SM/sensitivity.conf --tradeoff $SM/tradeoff.conf --collide $SM/collide.conf \
    --campaign $SM/campaign.conf --projectiles "$IN/proj.h5" -o "$OUT/s.h5"
expect 2 "variant 'bad': --set: frobnicate: unknown" "sensitivity: a variant of an unknown key" -- \
  $B/dustrim-sensitivity --config $SM/sensitivity.conf --tradeoff $SM/tradeoff.conf --collide $SM/collide.conf \
    --campaign $SM/campaign.conf --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" -o "$OUT/s.h5" \
    --set 'v5=bad: frobnicate=1'
expect 2 'nope\.h5: cannot read|nope\.h5' "stats: a missing --sensitivity file" -- \
  $B/dustrim-stats -o "$OUT/o.h5" --sensitivity "$IN/nope.h5" "$IN/shards"
expect 2 '--run' "summary: --run missing" -- \
  $B/dustrim-summary --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" --outcomes "$IN/stats/outcomes.h5" \
    --config $SM/collide.conf --campaign $SM/campaign.conf --stats $SM/stats.conf -o "$OUT/m.tex"
expect 2 "unknown or extra argument '--frobnicate'" "export: an unknown option" -- \
  $B/dustrim-export --frobnicate -o "$OUT/e" "$IN/c.h5"
expect 2 'synthetic\.shards: .*outside' "synth-shards: shards = 0" -- \
  $B/dustrim-synth-shards --set synthetic.shards=0 -o "$OUT/s"
expect 2 'unknown' "synth-outcomes: an unknown key" -- \
  $B/dustrim-synth-outcomes --set nosuch.key=1 -o "$OUT/o.h5"
expect 2 'outside|speed' "testscene: a value out of range" -- \
  $B/dustrim-testscene --config $SM/testscene.conf --set speed=-5 -o "$OUT/c.h5"
expect 2 '-o and --projectiles-out are required' "benchscene: outputs missing" -- \
  $B/dustrim-benchscene -o "$OUT/p.h5"

# --- damaged and foreign data --------------------------------------------
echo "not hdf5 at all" > "$IN/text.h5"
head -c 3000 "$IN/piles.h5" > "$IN/cut.h5"
dmg nanmass.h5 proj.h5 set /projectiles/mass 2 nan
dmg negr.h5 piles.h5 set /grains/radius 5 -1e-6
dmg nanr.h5 piles.h5 set /grains/radius 7 nan
dmg pos2.h5 piles.h5 cols /grains/position 2
dmg infpos.h5 piles.h5 set /grains/position 4 inf
dmg nomass.h5 piles.h5 del /grains/mass
dmg kind.h5 proj.h5 set /projectiles/kind 1 7
dmg por.h5 piles.h5 set /piles/porosity 0 1.5
dmg zerorad.h5 proj.h5 set /monomers/radius 0 0
dmg owner.h5 piles.h5 set /grains/pile 3 2
# offset + count past INT64_MAX (make fuzz, UBSan: signed overflow at the
# range check; fails without the fix under SANITIZE=1)
dmg ovf-proj.h5 proj.h5 set /projectiles/offset 0 9e18; $ED set "$IN/ovf-proj.h5" /projectiles/count 0 9e18
dmg ovf-pile.h5 piles.h5 set /piles/offset 0 9e18; $ED set "$IN/ovf-pile.h5" /piles/count 0 9e18
# overlap: grain 1 moved onto grain 0
cp "$IN/piles.h5" "$IN/overlap.h5"
for c in 0 1 2; do
  v=$(h5dump -d /grains/position -s "0,$c" -c "1,1" "$IN/piles.h5" | sed -n 's/^ *(0,[0-9]): //p')
  $ED set "$IN/overlap.h5" /grains/position $((3 + c)) "$v"
done
expect 2 'nothere\.h5: cannot read: No such file' "campaign: a missing piles file" -- camp "$IN/nothere.h5" "$IN/proj.h5"
expect 2 'text\.h5: not an HDF5 file' "campaign: a text file as piles" -- camp "$IN/text.h5" "$IN/proj.h5"
expect 2 'cut\.h5: (not an HDF5 file|cannot open HDF5 file \(truncated or damaged\?\))' \
  "campaign: a truncated piles file" -- camp "$IN/cut.h5" "$IN/proj.h5"
expect 2 "proj\.h5: holds a 'dustrim-projectiles' file, expected 'dustrim-piles'" \
  "campaign: projectiles given as piles" -- camp "$IN/proj.h5" "$IN/proj.h5"
expect 2 'nanmass\.h5: /projectiles/mass row 2: nan is not a finite number' \
  "campaign: a NaN projectile mass (was a NaN KE with exit 0)" -- camp "$IN/piles.h5" "$IN/nanmass.h5"
expect 2 'negr\.h5: /grains/radius row 5: -1e-06 must be > 0' "campaign: a negative grain radius" -- \
  camp "$IN/negr.h5" "$IN/proj.h5"
expect 2 'nanr\.h5: /grains/radius row 7: nan is not a finite number' "campaign: a NaN grain radius" -- \
  camp "$IN/nanr.h5" "$IN/proj.h5"
expect 2 'pos2\.h5: /grains/position has shape \([0-9]+, 2\), expected \([0-9]+, 3\)' \
  "campaign: an (n,2) positions array" -- camp "$IN/pos2.h5" "$IN/proj.h5"
expect 2 'infpos\.h5: /grains/position row 1 column 1: inf is not a finite number' \
  "campaign: an infinite position" -- camp "$IN/infpos.h5" "$IN/proj.h5"
expect 2 'nomass\.h5: missing dataset /grains/mass' "campaign: a missing dataset" -- \
  camp "$IN/nomass.h5" "$IN/proj.h5"
expect 2 'kind\.h5: /projectiles/kind row 1: 7 is outside \[0, 3\]' "campaign: an unknown projectile kind" -- \
  camp "$IN/piles.h5" "$IN/kind.h5"
expect 2 'por\.h5: /piles/porosity row 0: 1\.5 is outside \[0, 1\]' "campaign: a porosity above 1" -- \
  camp "$IN/por.h5" "$IN/proj.h5"
expect 2 'zerorad\.h5: /monomers/radius row 0: 0 must be > 0' "campaign: a zero monomer radius" -- \
  camp "$IN/piles.h5" "$IN/zerorad.h5"
expect 2 'owner\.h5: /grains/pile row 3: 2, but the row lies in pile 0' "campaign: a grain owned by another pile" -- \
  camp "$IN/owner.h5" "$IN/proj.h5"
expect 2 'ovf-proj\.h5: projectile 0: rows outside /monomers' \
  "campaign: a projectile's offset + count past INT64_MAX (was a signed overflow)" -- camp "$IN/piles.h5" "$IN/ovf-proj.h5"
expect 2 'ovf-pile\.h5: pile 0: rows 9000000000000000000\+9000000000000000000 outside /grains' \
  "campaign: a pile's offset + count past INT64_MAX (was a signed overflow)" -- camp "$IN/ovf-pile.h5" "$IN/proj.h5"
expect 2 'overlap\.h5: /grains/position rows 0 and 1 \(pile 0\): grains overlap' \
  "campaign: overlapping pile grains (were accepted)" -- camp "$IN/overlap.h5" "$IN/proj.h5"
expect 2 'nanmass\.h5: /projectiles/mass row 2' "collide: a NaN projectile mass" -- \
  $B/dustrim-collide --piles "$IN/piles.h5" --pile 0 --projectiles "$IN/nanmass.h5" --projectile 0 \
    --speed 1 --angle 0 --seed 1 -o "$OUT/c.h5"
expect 2 'overlap\.h5: /grains/position rows 0 and 1' "tradeoff: overlapping pile grains" -- \
  $B/dustrim-tradeoff --config $SM/tradeoff.conf --collide $SM/collide.conf --campaign $SM/campaign.conf \
    --piles "$IN/overlap.h5" --projectiles "$IN/proj.h5" -o "$OUT/t.h5"
expect 2 'overlap\.h5: /grains/position rows 0 and 1' "sensitivity: overlapping pile grains" -- \
  $B/dustrim-sensitivity --config $SM/sensitivity.conf --tradeoff $SM/tradeoff.conf --collide $SM/collide.conf \
    --campaign $SM/campaign.conf --piles "$IN/overlap.h5" --projectiles "$IN/proj.h5" -o "$OUT/s.h5"
expect 2 'nanmass\.h5: /projectiles/mass row 2' "grow: a NaN projectile mass" -- \
  $B/dustrim-grow --config $SM/grow.conf --projectiles "$IN/nanmass.h5" -o "$OUT/g.h5"
expect 2 'text\.h5: not an HDF5 file' "grow: a text file as the forest" -- \
  $B/dustrim-grow --config $SM/grow.conf --projectiles "$IN/proj.h5" --forest "$IN/text.h5" -o "$OUT/g.h5"
# a forest whose numbers are damaged: every reader checks its values (issue 16)
$B/dustrim-forest --config $SM/forest.conf --outcomes "$IN/stats/outcomes.h5" -o "$IN/forest.h5" \
  > /dev/null 2>&1
dmg nanthr.h5 forest.h5 set /models/gain_loss/threshold 0 nan
expect 2 'nanthr\.h5: /models/gain_loss/threshold row 0: nan is not a finite number' \
  "grow: a NaN split threshold in the forest" -- \
  $B/dustrim-grow --config $SM/grow.conf --projectiles "$IN/proj.h5" --forest "$IN/nanthr.h5" \
    --set predictor.name=forest -o "$OUT/g.h5"
dmg badrange.h5 forest.h5 set /models/dmass_gain/x_min 0 1e30
expect 2 'badrange\.h5: /models/dmass_gain/x_min, x_max row 0: \[1e\+30, .*\] is not a finite range' \
  "grow: a forest whose training range is upside down" -- \
  $B/dustrim-grow --config $SM/grow.conf --projectiles "$IN/proj.h5" --forest "$IN/badrange.h5" \
    --set predictor.name=forest -o "$OUT/g.h5"
expect 2 'nanmass\.h5: /projectiles/mass row 2' "summary: a NaN projectile mass" -- \
  $B/dustrim-summary --run smoke --piles "$IN/piles.h5" --projectiles "$IN/nanmass.h5" \
    --outcomes "$IN/stats/outcomes.h5" --config $SM/collide.conf --campaign $SM/campaign.conf --stats $SM/stats.conf -o "$OUT/m.tex"

# shards and outcomes
mkdir -p "$IN/s1" "$IN/s2" "$IN/s3" "$IN/s4" "$IN/s5" "$IN/s6"
cp "$IN/shards/shard-0.h5" "$IN/s1/"; $ED set "$IN/s1/shard-0.h5" /collisions/proj_mass 3 nan
cp "$IN/shards/shard-0.h5" "$IN/s2/"; $ED set "$IN/s2/shard-0.h5" /collisions/speed 1 -2
cp "$IN/shards/shard-0.h5" "$IN/s3/"; $ED set "$IN/s3/shard-0.h5" /collisions/porosity1 0 2
cp "$IN/shards/shard-0.h5" "$IN/s4/"; $ED del "$IN/s4/shard-0.h5" /collisions/ke
cp "$IN/shards/shard-0.h5" "$IN/s5/shard-9.h5"; $ED set "$IN/s5/shard-9.h5" /collisions/dmass 0 1e-3
cp "$IN/shards/shard-0.h5" "$IN/s6/"; $ED attr "$IN/s6/shard-0.h5" / seed 77
cp "$IN/stats/outcomes.h5" "$IN/nanke-out.h5"; $ED set "$IN/nanke-out.h5" /collisions/ke 4 nan
cp "$IN/stats/outcomes.h5" "$IN/nanspeed-out.h5"; $ED set "$IN/nanspeed-out.h5" /collisions/speed 3 nan
expect 2 's1/shard-0\.h5: /collisions/proj_mass row 3 \(collision [0-9]+\): nan is not a finite number' \
  "stats: a NaN projectile mass in a shard" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/s1"
expect 2 's2/shard-0\.h5: /collisions/speed row 1 \(collision [0-9]+\): -2 is outside \(0, inf\]' \
  "stats: a negative speed in a shard" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/s2"
expect 2 's3/shard-0\.h5: /collisions/porosity1 row 0 .*: 2 is outside \[0, 1\]' \
  "stats: a porosity of 2 after the impact" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/s3"
expect 2 's4/shard-0\.h5: missing dataset /collisions/ke' "stats: a shard without a column" -- \
  $B/dustrim-stats -o "$OUT/o.h5" "$IN/s4"
expect 2 'duplicate collision indices hold different results \(the first: index 0\)' \
  "stats: conflicting duplicates (were only noted)" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/shards" "$IN/s5"
expect 2 'other/shard-0\.h5: from another campaign than .*: its run seed differs' \
  "stats: a shard of another campaign (was merged, exit 0)" -- \
  $B/dustrim-stats -o "$OUT/o.h5" "$IN/shards/shard-0.h5" "$IN/other"
expect 2 's6/shard-0\.h5: from another campaign than .*run seed differs \(77' \
  "stats: a shard whose seed attribute was changed" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/shards/shard-1.h5" "$IN/s6"
expect 2 "outcomes\.h5: holds a 'dustrim-outcomes' file, expected 'dustrim-shard'" \
  "stats: an outcomes file given as a shard" -- $B/dustrim-stats -o "$OUT/o.h5" "$IN/stats/outcomes.h5"
expect 2 "shard-0\.h5: holds a 'dustrim-shard' file, expected 'dustrim-outcomes'" \
  "forest: a shard given as outcomes" -- \
  $B/dustrim-forest --config $SM/forest.conf --outcomes "$IN/shards/shard-0.h5" -o "$OUT/f.h5"
expect 2 'nanke-out\.h5: /collisions/ke row 4 .*nan is not a finite number' "forest: a NaN KE in outcomes" -- \
  $B/dustrim-forest --config $SM/forest.conf --outcomes "$IN/nanke-out.h5" -o "$OUT/f.h5"
expect 2 'nanspeed-out\.h5: /collisions/speed row 3' "summary: a NaN speed in outcomes" -- \
  $B/dustrim-summary --run smoke --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" \
    --outcomes "$IN/nanspeed-out.h5" --config $SM/collide.conf --campaign $SM/campaign.conf --stats $SM/stats.conf -o "$OUT/m.tex"

# collision files
dmg c-nanr.h5 c.h5 set /grains/radius 2 nan
dmg c-pos2.h5 c.h5 cols /grains/initial_position 2
expect 2 'c-nanr\.h5: /grains/radius row 2: nan is not a finite number' "render: a NaN radius in a collision file" -- \
  $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-nanr.h5"
expect 2 'c-pos2\.h5: /grains/initial_position has shape \([0-9]+, 2\), expected' \
  "render: an (n,2) position array" -- $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-pos2.h5"
# the outcome analysis's reader of collision files (outcome_load_collision:
# render's fate panels, export's fate column) checks its values too
dmg c-nanmass.h5 c.h5 set /grains/mass 4 nan
dmg c-origin.h5 c.h5 set /grains/origin 3 7
dmg c-nanfinal.h5 c.h5 set /final/position 5 nan
dmg c-fc.h5 c.h5 num / first_contact_y inf
dmg c-final2.h5 c.h5 cols /final/position 2
expect 2 'c-nanmass\.h5: /grains/mass row 4: nan is not a finite number' \
  "render: a NaN grain mass in a collision file (was drawn, exit 0; no panel is left)" -- \
  $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-nanmass.h5"
expect 2 'c-origin\.h5: /grains/origin:? row 3:? (is )?7' "render: a grain origin of 7" -- \
  $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-origin.h5"
expect 2 'c-nanfinal\.h5: /final/position row 1 column 2: nan is not a finite number' \
  "export: a NaN end position (was classified, exit 0)" -- $B/dustrim-export -o "$OUT/e" "$IN/c-nanfinal.h5"
expect 2 'c-fc\.h5: attribute first_contact_y: inf is not a finite number' \
  "render: an infinite first contact point" -- \
  $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-fc.h5"
expect 2 'c-final2\.h5: /final/position has shape \([0-9]+, 2\), expected \([0-9]+, 3\)' \
  "render: an (n,2) end position array" -- $B/dustrim-render --config $SM/render.conf -o "$OUT" "$IN/c-final2.h5"
# render --select reads the outcome table: its values are checked (a NaN KE
# was skipped and another collision chosen, exit 0)
expect 2 'nanke-out\.h5: /collisions/ke row 4 .*nan is not a finite number' \
  "render --select: a NaN KE in the outcome table (was skipped, exit 0)" -- \
  $B/dustrim-render --select "$IN/nanke-out.h5" --config $SM/render.conf
cp "$IN/stats/outcomes.h5" "$IN/negke-out.h5"; $ED set "$IN/negke-out.h5" /collisions/ke 2 -1e-12
expect 2 'negke-out\.h5: /collisions/ke row 2 .*-1e-12 is outside \[0, inf\]' \
  "render --select: a negative KE (was skipped, exit 0)" -- \
  $B/dustrim-render --select "$IN/negke-out.h5" --config $SM/render.conf
cp "$IN/stats/outcomes.h5" "$IN/dupidx-out.h5"; $ED set "$IN/dupidx-out.h5" /collisions/index 1 0
expect 2 'dupidx-out\.h5: /collisions/index rows 0 and 1 both hold collision 0 \(select\.index\)' \
  "render --select: two rows of one collision index (the last was taken, exit 0)" -- \
  $B/dustrim-render --select "$IN/dupidx-out.h5" --config $SM/render.conf --set select.by=index --set select.index=0
expect 2 'c-nanr\.h5: /grains/radius row 2' "export: a NaN radius in a collision file" -- \
  $B/dustrim-export -o "$OUT/e" "$IN/c-nanr.h5"
expect 2 'text\.h5: not an HDF5 file' "export: a text file as the collision" -- \
  $B/dustrim-export -o "$OUT/e" "$IN/text.h5"

# --- the filesystem ------------------------------------------------------
expect 2 'no/such/dir/p\.h5: cannot create its lock file: No such file or directory \(does the folder exist\?\)' \
  "pile: an output in a missing folder" -- \
  $B/dustrim-pile --config "$IN/pile.conf" -o "$OUT/no/such/dir/p.h5"
mkdir -p "$IN/taken"
expect 2 'stats: .*is a folder, expected an output file name|taken: is a folder' "stats: the output name is a folder" -- \
  $B/dustrim-stats -o "$IN/taken" --tables "$OUT/t" --summary "$OUT/s.txt" --macros "$OUT/m.tex" "$IN/shards"
# a second campaign process on one shard
mkdir -p "$T/lock"
( exec 9>> "$T/lock/shard-0.h5.part"; flock 9; sleep 30 ) & locker=$!
for _ in $(seq 50); do [ -e "$T/lock/shard-0.h5.part" ] && break; sleep 0.1; done
sleep 0.3
rm -rf "$OUT"; mkdir -p "$OUT"
$B/dustrim-campaign "${CAMP[@]}" --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" --shard 0 \
  -o "$T/lock/shard-0.h5" > /dev/null 2> "$T/stderr"; rc=$?
kill $locker 2> /dev/null; wait $locker 2> /dev/null
if [ $rc = 2 ] && tail -1 "$T/stderr" | grep -q 'shard-0\.h5\.part: another dustrim-campaign is running this shard' &&
   [ ! -e "$T/lock/shard-0.h5" ]; then ok "campaign: a second process on one shard: exit 2, named"
else bad "campaign: a second process on one shard: exit $rc, $(tail -1 "$T/stderr")"; fi

# full disk and read-only folder (root: tmpfs mounts)
FULL=$T/full RO=$T/ro
mkdir -p "$FULL" "$RO"
if mount -t tmpfs -o size=16k tmpfs "$FULL" 2> /dev/null; then
  MOUNTS+=("$FULL")
  full() {  # NAME REGEX -- COMMAND (writes into $FULL; FILL=1: the disk filled to the last byte first)
    local name=$1 re=$2; shift 2; [ "$1" = -- ] && shift
    rm -rf "${FULL:?}"/* "$FULL"/.[!.]* 2> /dev/null
    [ "${FILL:-0}" = 1 ] && head -c 1M /dev/zero > "$FULL/.fill" 2> /dev/null
    "$@" > /dev/null 2> "$T/stderr"; local rc=$?
    local last; last=$(tail -n 1 "$T/stderr"); local left; left=$(find "$FULL" -mindepth 1 ! -type d ! -name .fill)
    if [ $rc = 2 ] && grep -qE -- "$re" <<< "$last" && [ -z "$left" ]; then ok "full disk, $name: ${last:0:150}"
    else bad "full disk, $name: exit $rc, '$last', left '$left'"; fi
  }
  NOSPC='No space left on device \(the disk is full\); nothing was written'
  full "pile (was SIGSEGV in HDF5's exit handler)" "p\.h5: write failed: $NOSPC" -- \
    $B/dustrim-pile --config "$IN/pile.conf" -o "$FULL/p.h5" --table "$FULL/p.dat"
  full "agg" "pr\.h5: write failed: $NOSPC" -- $B/dustrim-agg --config $SM/agg.conf -o "$FULL/pr.h5" --table "$FULL/pr.dat"
  full "stats" "write failed: $NOSPC" -- $B/dustrim-stats -o "$FULL/o.h5" "$IN/shards"
  # outcomes.h5 fits, a table does not: outcomes.h5 is taken back, and no
  # table is left (they are staged in a folder beside tables/ and moved in
  # only when every output is written)
  full "stats, a later output" "tables\.tmp-[A-Za-z0-9]+/[a-z-]+\.dat: write failed: $NOSPC" -- \
    $B/dustrim-stats -o "$IN/o-ok.h5" --tables "$FULL/tables" --summary "$IN/s.txt" --macros "$IN/m.tex" "$IN/shards"
  [ ! -e "$IN/o-ok.h5" ] && ok "full disk, stats: outcomes.h5 taken back after a later failure" ||
    bad "full disk, stats: outcomes.h5 left after a later failure"
  full "synth-shards" "write failed: $NOSPC" -- \
    $B/dustrim-synth-shards --set synthetic.collisions=3000 --set synthetic.shards=1 -o "$FULL/s"
  full "testscene" "c\.h5: write failed: $NOSPC" -- $B/dustrim-testscene --config $SM/testscene.conf -o "$FULL/c.h5"
  full "grow" "write failed: $NOSPC" -- $B/dustrim-grow --config $SM/grow.conf --predictor constant --set run.realisations=1 \
    --set run.collisions=50 --projectiles "$IN/proj.h5" -o "$FULL/g.h5" --tables "$FULL/t"
  full "export" "e\.(h5|xdmf|dump): write failed: $NOSPC" -- $B/dustrim-export -o "$FULL/e" "$IN/c.h5"
  # the campaign: the shard does not fit; its checkpoint stays, to resume
  rm -rf "${FULL:?}"/*
  $B/dustrim-campaign "${CAMP[@]}" --set collisions=3 --set strata_ke=none --set strata_counts=none --set shards=1 --set run.t_end=1e-8 \
    --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" --shard 0 -o "$FULL/s.h5" > /dev/null 2> "$T/stderr"
  rc=$?
  if [ $rc = 2 ] && tail -1 "$T/stderr" | grep -qE "s\.h5(\.part)?: (write failed|cannot append to the checkpoint): No space left" &&
     [ ! -e "$FULL/s.h5" ] && [ -z "$(find "$FULL" -name '*.tmp*' -o -name '.*.lock')" ]; then
    ok "full disk, campaign: exit 2, named, no shard or temporary (the checkpoint stays to resume)"
  else bad "full disk, campaign: exit $rc, $(tail -1 "$T/stderr")"; fi
  full "synth-outcomes" "o\.h5: write failed: $NOSPC" -- $B/dustrim-synth-outcomes -o "$FULL/o.h5"
  full "collide" "c\.h5: write failed: $NOSPC" -- $B/dustrim-collide --piles "$IN/piles.h5" --pile 0 \
    --projectiles "$IN/proj.h5" --projectile 0 --speed 1 --angle 0 --seed 1 -o "$FULL/c.h5"
  full "forest" "f\.h5: write failed: $NOSPC" -- $B/dustrim-forest --config $SM/forest.conf \
    --outcomes "$IN/stats/outcomes.h5" -o "$FULL/f.h5" --metrics "$FULL/f.dat" --macros "$FULL/f.tex"
  # the tradeoff's reference cache elsewhere, so that its own output meets the full disk
  full "tradeoff" "t\.h5: write failed: $NOSPC" -- $B/dustrim-tradeoff --config $SM/tradeoff.conf \
    --collide $SM/collide.conf --campaign $SM/campaign.conf --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" \
    --set max_pile_grains=5000 --set high_aggregate_q=none -o "$FULL/t.h5" --table "$FULL/t.dat" --macros "$FULL/t.tex" --cache "$IN/tcache.h5"
  full "tradeoff, its reference cache" "tc\.h5: write failed: $NOSPC" -- $B/dustrim-tradeoff --config $SM/tradeoff.conf \
    --collide $SM/collide.conf --campaign $SM/campaign.conf --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" \
    --set max_pile_grains=5000 --set high_aggregate_q=none -o "$IN/t-ok.h5" --cache "$FULL/tc.h5"
  [ ! -e "$IN/t-ok.h5" ] && ok "full disk, tradeoff: no output after its cache failed" ||
    bad "full disk, tradeoff: output left after its cache failed"
  sed -e 's/^max_pile_grains = .*/max_pile_grains = 5000/' -e 's/^high_aggregate_q = .*/high_aggregate_q = none/' \
    $SM/tradeoff.conf > "$IN/sens-tradeoff.conf"
  # the run cache elsewhere, so that the output itself meets the full disk
  full "sensitivity" "s\.h5: write failed: $NOSPC" -- $B/dustrim-sensitivity --config $SM/sensitivity.conf \
    --tradeoff "$IN/sens-tradeoff.conf" --collide $SM/collide.conf --campaign $SM/campaign.conf \
    --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" -o "$FULL/s.h5" --runs "$FULL/s.dat" --macros "$FULL/s.tex" \
    --cache "$IN/scache.h5"
  full "sensitivity, its run cache" "sc\.h5: write failed: $NOSPC" -- $B/dustrim-sensitivity \
    --config $SM/sensitivity.conf --tradeoff "$IN/sens-tradeoff.conf" --collide $SM/collide.conf \
    --campaign $SM/campaign.conf --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" -o "$IN/s-ok.h5" \
    --cache "$FULL/sc.h5"
  [ ! -e "$IN/s-ok.h5" ] && ok "full disk, sensitivity: no output after its cache failed" ||
    bad "full disk, sensitivity: output left after its cache failed"
  # libpng's own "Write Error" (exit 1) was all a full disk gave
  full "render (was 'libpng: Write Error', exit 1)" "panel-a\.png: write failed: $NOSPC" -- \
    $B/dustrim-render --config $SM/render.conf -o "$FULL" "$IN/c.h5"
  full "render --sequence" "frame-0000\.png: write failed: $NOSPC" -- \
    $B/dustrim-render --sequence --config $SM/render.conf -o "$FULL" "$IN/c.h5"
  FILL=1 full "summary (a disk filled to the last byte)" "m\.tex: write failed: $NOSPC" -- \
    $B/dustrim-summary --run smoke --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" \
      --outcomes "$IN/stats/outcomes.h5" --config $SM/collide.conf --campaign $SM/campaign.conf --stats $SM/stats.conf -o "$FULL/m.tex"
  FILL=1 full "benchscene (a disk filled to the last byte)" "p\.h5: write failed: $NOSPC" -- \
    $B/dustrim-benchscene --set n=50 -o "$FULL/p.h5" --projectiles-out "$FULL/q.h5"
  # figures: gnuplot exits 0 on a full disk and left a truncated PNG that make
  # called up to date; every figure rule runs pipeline/figcheck.sh after it
  rm -rf "${FULL:?}"/* "$FULL"/.[!.]*
  gnuplot -e "out='$FULL/pile-library'; fmt='png'; table='$IN/piles.dat'" figures/pile-library.gp 2> /dev/null
  grc=$?
  pipeline/figcheck.sh "$FULL/pile-library.png" 2> "$T/stderr"; rc=$?
  if [ $grc = 0 ] && [ $rc = 2 ] && [ ! -e "$FULL/pile-library.png" ] &&
     tail -1 "$T/stderr" | grep -q 'pile-library\.png: truncated (no IEND chunk at its end); is the disk full'; then
    ok "full disk, figures: gnuplot exits $grc, figcheck.sh: exit 2, named, the truncated PNG removed"
  else bad "full disk, figures: gnuplot exit $grc, figcheck exit $rc, $(tail -1 "$T/stderr")"; fi
  gnuplot -e "out='$T/fig-ok'; fmt='png'; table='$IN/piles.dat'" figures/pile-library.gp 2> /dev/null
  gnuplot -e "out='$T/fig-ok'; fmt='pdf'; table='$IN/piles.dat'" figures/pile-library.gp 2> /dev/null
  head -c 3000 "$T/fig-ok.pdf" > "$T/fig-cut.pdf"
  pipeline/figcheck.sh "$T/fig-ok.png" "$T/fig-ok.pdf" 2> /dev/null && [ -e "$T/fig-ok.png" ] &&
    ! pipeline/figcheck.sh "$T/fig-cut.pdf" 2> /dev/null &&
    ok "figcheck.sh keeps whole figures (PNG, PDF) and refuses a truncated PDF" ||
    bad "figcheck.sh: whole figures refused or a truncated PDF kept"
else
  for c in pile agg stats stats-later synth-shards testscene grow export campaign synth-outcomes collide forest \
           tradeoff tradeoff-cache tradeoff-cache-output sensitivity sensitivity-cache sensitivity-cache-output render render-sequence summary benchscene figures figcheck; do
    skip "full disk, $c: needs root for a tmpfs"
  done
fi
if mount -t tmpfs -o ro,size=64k tmpfs "$RO" 2> /dev/null; then
  MOUNTS+=("$RO")
  ROFS='Read-only file system \(the filesystem is mounted read-only\)'
  expect 2 "ro/p\.h5: cannot create its lock file: $ROFS" "pile: a read-only filesystem (was 'does the folder exist?')" -- \
    $B/dustrim-pile --config "$IN/pile.conf" -o "$RO/p.h5"
  expect 2 "ro/o\.h5: cannot create its lock file: $ROFS" "stats: a read-only filesystem" -- \
    $B/dustrim-stats -o "$RO/o.h5" --tables "$OUT/t" --summary "$OUT/s" --macros "$OUT/m" "$IN/shards"
  expect 2 "ro/m\.tex: cannot create its lock file: $ROFS" "summary: a read-only filesystem" -- \
    $B/dustrim-summary --run smoke --piles "$IN/piles.h5" --projectiles "$IN/proj.h5" \
      --outcomes "$IN/stats/outcomes.h5" --config $SM/collide.conf --campaign $SM/campaign.conf --stats $SM/stats.conf -o "$RO/m.tex"
else
  for c in pile stats summary; do skip "read-only filesystem, $c: needs root for a mount"; done
fi
echo "# test_bad_input.sh: $n checks, $fail failed, $skipped skipped"
exit $fail
