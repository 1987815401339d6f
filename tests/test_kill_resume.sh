#!/usr/bin/env bash
# Fault test (issue 16): dustrim-campaign killed with SIGKILL at several
# moments of a shard (after 1, 2, ... finished collisions, and once at a
# random moment in a collision), then run again each time, ends with the
# same shard as an uninterrupted run (every column but cpu_s, every root
# attribute) and leaves no checkpoint, temporary or lock file.  The forest
# and grow stages, killed at three moments each and run again, write the
# same bytes as an uninterrupted run (a kill leaves at most the killed
# writer's own temporary, never a file under an output's name).
set -u
cd "$(dirname "$0")/.."
B=build/bin
T=$(mktemp -d /tmp/dustrim-kill.XXXXXX)
trap 'rm -rf "$T"' EXIT
export DUSTRIM_GIT=test-kill OMP_NUM_THREADS=1
n=0; fail=0
check() { n=$((n+1)); if eval "$2"; then echo "ok $n - $1"; else echo "not ok $n - $1"; fail=1; fi; }
cat > "$T/pile.conf" <<'CONF'
[geometry]
pile_radius = 25e-6
[grains]
r_max = 4e-6
[library]
count = 2
methods = bpd, bam1
[bpd]
thickness_min = 12e-6
thickness_max = 14e-6
[bam1]
thickness_min = 12e-6
thickness_max = 14e-6
[measure]
samples = 4096
CONF
$B/dustrim-pile --config "$T/pile.conf" -o "$T/piles.h5" 2> /dev/null
$B/dustrim-agg --config pipeline/config/smoke/agg.conf -o "$T/proj.h5" --table "$T/proj.dat" 2> /dev/null
ARGS=(--config pipeline/config/smoke/collide.conf --campaign pipeline/config/smoke/campaign.conf
      --set collisions=40 --set shards=1 --set run.t_end=4e-8 --set campaign.balance=interleave
      --piles "$T/piles.h5" --projectiles "$T/proj.h5" --shard 0)
$B/dustrim-campaign "${ARGS[@]}" -o "$T/whole.h5" 2> /dev/null
check "the uninterrupted shard is written" '[ -s "$T/whole.h5" ]'

part="$T/k.h5.part"
rows() {  # finished rows in the checkpoint: (size - header) / row length
  [ -e "$part" ] || { echo 0; return; }
  local size hl; size=$(stat -c %s "$part"); hl=$(head -1 "$part" | wc -c)
  echo $(( (size - hl) / ROWLEN ))
}
# row length: record + checksum; learn it from a run stopped after one collision
$B/dustrim-campaign "${ARGS[@]}" --stop-after 1 -o "$T/probe.h5" 2> /dev/null
ROWLEN=$(( $(stat -c %s "$T/probe.h5.part") - $(head -1 "$T/probe.h5.part" | wc -c) ))
check "a checkpoint row is $ROWLEN bytes" '[ "$ROWLEN" -gt 100 ]'

kills=0
for want in 1 3 3 6 9; do  # kill after this many rows (3 twice: killed again at the same row)
  $B/dustrim-campaign "${ARGS[@]}" -o "$T/k.h5" > /dev/null 2> "$T/log" & pid=$!
  for _ in $(seq 1 600); do
    [ "$(rows)" -ge "$want" ] && break
    kill -0 $pid 2> /dev/null || break
    sleep 0.02
  done
  # a random moment inside the next collision
  sleep "0.0$((RANDOM % 9))"
  if kill -9 $pid 2> /dev/null; then kills=$((kills+1)); fi
  wait $pid 2> /dev/null
done
check "$kills kills during the shard (each left its checkpoint)" '[ "$kills" -ge 4 ] && [ ! -e "$T/k.h5" ]'
$B/dustrim-campaign "${ARGS[@]}" -o "$T/k.h5" 2> "$T/log"
check "the last run resumes and finishes" 'grep -q "resuming after" "$T/log" && [ -s "$T/k.h5" ]'
check "the resumed shard equals the uninterrupted one (cpu_s aside)" \
  'h5diff -q --exclude-path /collisions/cpu_s "$T/whole.h5" "$T/k.h5" > /dev/null 2>&1'
check "no checkpoint, temporary or lock file is left" \
  '[ ! -e "$part" ] && [ -z "$(find "$T" -name "k.h5.tmp*" -o -name ".k.h5*lock")" ]'

# forest and grow: kill at 3 moments, then a full run; outputs byte-identical
$B/dustrim-synth-outcomes --set rows=700 -o "$T/outcomes.h5" 2> /dev/null
FOREST=(--set grid.n_trees=15 --set grid.max_depth=0,6 --set grid.min_leaf=1 --set grid.max_features=0
        --set grid.folds=3 --outcomes "$T/outcomes.h5")
GROW=(--config pipeline/config/smoke/grow.conf --predictor constant --set run.realisations=40
      --projectiles "$T/proj.h5")
stage_kill() {  # NAME OUTPUT-OPTION-BUILDER: $1 name, then the program and its arguments
  local name=$1; shift
  "$@" -o "$T/$name-a.h5" > /dev/null 2>&1
  local k=0
  for d in 0.03 0.1 0.25; do
    "$@" -o "$T/$name-b.h5" > /dev/null 2>&1 & local pid=$!
    sleep $d
    kill -9 $pid 2> /dev/null && k=$((k+1))
    wait $pid 2> /dev/null
    [ -e "$T/$name-b.h5" ] && { echo "# $name: output present after the kill at $d s (finished first)"; rm -f "$T/$name-b.h5"; }
  done
  "$@" -o "$T/$name-b.h5" > /dev/null 2>&1
  check "$name: killed $k times, then run again: byte-identical to an uninterrupted run" \
    '[ $k -ge 1 ] && [ -s "$T/$name-a.h5" ] && cmp -s "$T/$name-a.h5" "$T/$name-b.h5"'
}
stage_kill forest $B/dustrim-forest "${FOREST[@]}" --metrics "$T/fm.dat" --macros "$T/fm.tex"
stage_kill grow $B/dustrim-grow "${GROW[@]}" --tables "$T/gt"
exit $fail
