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
K=(--set collisions=2 --set shards=2 --set speed_min=60 --set speed_max=100 --set monomer_fraction=0
   --set balance=interleave)
$b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${S[@]}" "${K[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --shard 0 -o "$tmp/shard.h5" 2> /dev/null
args=$($b/dustrim-campaign --config $c/collide.conf --campaign $c/campaign.conf "${K[@]}" \
  --piles "$tmp/piles.h5" --projectiles "$tmp/proj.h5" --print-args 0)
$b/dustrim-collide --config $c/collide.conf "${S[@]}" --piles "$tmp/piles.h5" \
  --projectiles "$tmp/proj.h5" $args --frames -o "$tmp/c.h5" > /dev/null 2>&1
set +e
build/tests/test_outcome "$tmp/c.h5" "$tmp/shard.h5" 0
