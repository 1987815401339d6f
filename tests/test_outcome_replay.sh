#!/usr/bin/env bash
# A stored engine collision, analysed again by a second route, agrees with
# the outcome the campaign computed in memory (issue 4, "Done means"): the
# smoke libraries, a two-collision campaign shard, the replay of its first
# collision with dustrim-collide --frames, then build/tests/test_outcome in
# check mode (BFS for lost grains, the direct formula for displaced ones,
# rim_measure over the BFS-attached grains for the rim after).
set -u
tmp=$(mktemp -d /tmp/dustrim-replay.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
b=build/bin; c=pipeline/config/smoke
set -e
$b/dustrim-pile --config $c/pile.conf --set library.count=2 -o "$tmp/piles.h5" 2> /dev/null
$b/dustrim-agg --config $c/agg.conf -o "$tmp/proj.h5" 2> /dev/null
S=(--set run.t_end=3e-7)
K=(--set collisions=2 --set strata_ke=none --set strata_counts=none --set shards=2 --set speed_min=60 --set speed_max=100 --set monomer_fraction=0
   --set balance=interleave)
$b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${S[@]}" "${K[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --shard 0 -o "$tmp/shard.h5" 2> /dev/null
args=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${K[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --print-args 0)
$b/dustrim-collide --config $c/collide.conf "${S[@]}" --piles "$tmp/piles.h5" \
  --projectiles "$tmp/proj.h5" $args --frames -o "$tmp/c.h5" > /dev/null 2>&1
set +e
build/tests/test_outcome "$tmp/c.h5" "$tmp/shard.h5" 0 || exit 1


# Replays are bit for bit (issue 13): every collision of a six-collision
# campaign, replayed alone from --print-args (reals as C99 hexadecimal
# floats, the angle in radians: through degrees the angle came back an ulp
# off in 7 of 23 collisions), gives a record identical in every column to
# the campaign's, outcome columns included (dustrim-collide -o runs the same
# outcome analysis), but for the collision index, the CPU time and the
# campaign design's stratum and weights (a lone collision belongs to no design).
K6=(--set collisions=6 --set strata_ke=none --set strata_counts=none --set shards=1 --set balance=interleave)
$b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${S[@]}" "${K6[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --shard 0 -o "$tmp/six.h5" 2> /dev/null
# every /collisions column of a file, one line each: name v0 v1 ... (exact, %a)
cols() { h5dump -A 0 -m %a -w 0 -g /collisions "$1" | awk '
  /DATASET "/ { split($0, q, "\""); name = q[2] }
  /^ *\([0-9]+\):/ { sub(/^ *\([0-9]+\): */, ""); gsub(/,/, " "); vals = vals " " $0 }
  /^ *DATA \{/ { vals = "" }
  /^ *\}/ && name != "" && vals != "" { print name, vals; vals = ""; name = "" }'; }
cols "$tmp/six.h5" > "$tmp/six.cols"
bad=0
for i in 0 1 2 3 4 5; do
  a=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${K6[@]}" \
    --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --print-args $i)
  $b/dustrim-collide --config $c/collide.conf "${S[@]}" --campaign $c/campaign.conf \
    --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" $a -o "$tmp/r$i.h5" > /dev/null 2>&1 || {
    echo "not ok - replay $i failed: $a"; bad=1; continue; }
  diff=$(cols "$tmp/r$i.h5" | awk -v i=$i 'NR == FNR { v[$1] = $(i + 2); next }
    $1 != "index" && $1 != "cpu_s" && $1 != "stratum" && $1 != "w_log" && $1 != "w_uniform" && (!($1 in v) || v[$1] != $2) { printf " %s(%s vs %s)", $1, $2, v[$1] }
    { n++ } END { if (n != length(v) || n < 30) printf " %d columns against %d", n, length(v) }' \
    "$tmp/six.cols" -)
  lost=$(awk -v i=$i '$1 == "lost_pile" { print $(i + 2) }' "$tmp/six.cols")
  if [ -z "$diff" ]; then echo "ok - replay of collision $i: record identical (lost $lost)"
  else echo "not ok - replay of collision $i differs:$diff"; bad=1; fi
done
# The picture is the record (issue 13): dustrim-render's fate panels and
# dustrim-export's fate column classify with the outcome module, so their
# counts of the end frame equal the record's (the renderer used to have its
# own rule: t = 0 reference, radial displacement, tolerance 0.02), on
# collision 3 of the six (a 128-monomer aggregate at 14 m/s).
# With thresholds of its own (displaced beyond 0.01 %, not 1 %), passed to the
# collision's record and to both pictures with --campaign.
a3=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${K6[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --print-args 3)
sed 's/^displace_fraction.*/displace_fraction = 1e-4/' $c/campaign.conf > "$tmp/camp.conf"
$b/dustrim-collide --config $c/collide.conf "${S[@]}" --campaign "$tmp/camp.conf" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" $a3 --frames -o "$tmp/c2.h5" > /dev/null 2>&1
rec() { h5dump -w 0 -d "/collisions/$2" "$1" | awk -F'[:,]' '/\(0\)/ {gsub(/ /, ""); print $2; exit}'; }
lost=$(rec "$tmp/c2.h5" lost_pile); disp=$(rec "$tmp/c2.h5" displaced_pile)
mkdir -p "$tmp/panels"
$b/dustrim-render --config $c/render.conf --campaign "$tmp/camp.conf" -o "$tmp/panels" "$tmp/c2.h5" \
  2> /dev/null
rl=$(sed -n 's/^n_lost = //p' "$tmp/panels/panels.gp"); rd=$(sed -n 's/^n_displaced = //p' "$tmp/panels/panels.gp")
if [ -n "$lost" ] && [ "$rl" = "$lost" ] && [ "$rd" = "$disp" ] && [ "$lost" -gt 0 ] && [ "$disp" -gt 0 ]; then
  echo "ok - render's fate panels count the record's classes (lost $rl, displaced $rd)"
else echo "not ok - render counts lost $rl displaced $rd, the record $lost and $disp"; bad=1; fi
$b/dustrim-export --set export.frame=end --campaign "$tmp/camp.conf" -o "$tmp/x" "$tmp/c2.h5" 2> /dev/null
vals() { h5dump -w 0 -d "$2" "$1" | awk '/\([0-9]+\):/ {sub(/^ *\([0-9]+\): */, ""); gsub(/,/, " "); printf "%s ", $0}'; }
xc=$(paste <(vals "$tmp/x.h5" /grains/origin | tr -s ' ' '\n') <(vals "$tmp/x.h5" /grains/fate | tr -s ' ' '\n') |
  awk '$1 == 0 { n[$2]++ } END { printf "%d %d", n[2], n[1] }')
if [ "$xc" = "$lost $disp" ]; then echo "ok - export's fate column counts the record's classes (lost, displaced: $xc)"
else echo "not ok - export counts (lost, displaced) $xc, the record $lost $disp"; bad=1; fi
exit $bad
