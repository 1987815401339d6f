#!/usr/bin/env bash
# Fault test (issue 16): dustrim-campaign killed with SIGKILL at several
# moments of a shard (after 1, 2, ... finished collisions, and once at a
# random moment in a collision), then run again each time, ends with the
# same shard as an uninterrupted run (every column but cpu_s, every root
# attribute) and leaves no checkpoint, temporary or lock file.  The forest
# and grow stages, killed at three moments each and run again, write the
# same bytes as an uninterrupted run (a kill leaves at most the killed
# writer's own temporary, never a file under an output's name).  The same
# for the other long stages: collide (dustrim-collide, the render stage's
# replay with frames; every byte but the CPU seconds), tradeoff (with its
# reference cache; every number but the CPU seconds and what is computed
# from them) and render (the panels and the animation frames: every file
# byte-identical).  After every kill, each file present under an output's
# name must equal the uninterrupted run's: a kill never leaves a partial
# output.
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
      --set collisions=40 --set strata_ke=none --set strata_counts=none --set shards=1 --set run.t_end=4e-8 --set campaign.balance=interleave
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
kills_total=0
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
  kills_total=$((kills_total + k))
}
stage_kill forest $B/dustrim-forest "${FOREST[@]}" --metrics "$T/fm.dat" --macros "$T/fm.tex"
stage_kill grow $B/dustrim-grow "${GROW[@]}" --tables "$T/gt"

# kill_at NAME SAME DELAYS -- COMMAND...: COMMAND with @OUT@ standing for
# its output (a file or a folder); SAME A B says whether two outputs agree.
# An uninterrupted run writes NAME-a; then COMMAND writing NAME-b is killed
# after each of DELAYS seconds (what a kill left must agree with NAME-a, file
# by file, temporaries aside), and finally run to the end.
kill_at() {
  local name=$1 same=$2 delays=$3; shift 3; [ "$1" = -- ] && shift
  local a="$T/$name-a" b="$T/$name-b"
  "${@//@OUT@/$a}" > /dev/null 2>&1
  local k=0 partial=""
  for d in $delays; do
    "${@//@OUT@/$b}" > /dev/null 2>&1 & local pid=$!
    sleep "$d"
    kill -9 $pid 2> /dev/null && k=$((k+1))
    wait $pid 2> /dev/null
    if [ -d "$a" ]; then
      for f in $(find "$b" -type f ! -name "*.tmp*" ! -name ".*" 2> /dev/null); do
        cmp -s "$f" "$a/${f#"$b"/}" || partial="$partial ${f#"$T"/}"
      done
    elif [ -e "$b" ]; then
      $same "$a" "$b" || partial="$partial ${b#"$T"/}"
      echo "# $name: output present after the kill at $d s (finished first)"
    fi
  done
  kills_total=$((kills_total + k))
  check "$name: $k kills left no partial output (${partial:-none})" '[ -z "$partial" ]'
  "${@//@OUT@/$b}" > /dev/null 2>&1
  check "$name: killed $k times, then run again: the same output as an uninterrupted run" \
    '[ $k -ge 2 ] && [ -e "$a" ] && $same "$a" "$b"'
  # the killed runs' temporaries are gone: the last run swept them (src/ofile.c)
  local left; left=$(find "$T" -path "$b*" -name "*.tmp-*")
  check "$name: no temporary of a killed run is left (${left:-none})" '[ -z "$left" ]'
}
same_bytes() { if [ -d "$1" ]; then diff -r -q "$1" "$2" > /dev/null; else cmp -s "$1" "$2"; fi; }
# a collision file: every dataset and attribute but the CPU seconds (the
# record's cpu_s, the root's wall_s)
h5attrs() { h5dump -A "$1" | tail -n +2 |
            awk '/ATTRIBUTE "wall_s"/ {skip = 1} !skip {print} skip && /^   }$/ {skip = 0}'; }
same_collision() {
  h5diff -q --exclude-path /collisions/cpu_s --exclude-attribute / "$1" "$2" > /dev/null 2>&1 &&
  cmp -s <(h5attrs "$1") <(h5attrs "$2")
}
# tradeoff.h5 with its table and macros beside it: every number but those
# measured in CPU seconds (cpu_s, cpu_mean, speedup_cpu and the macros and
# table columns made from them)
same_tradeoff() {
  h5diff -q --exclude-path /collisions/cpu_s --exclude-path /runs/cpu_s \
    --exclude-path /settings/cpu_mean --exclude-path /settings/speedup_cpu "$1" "$2" > /dev/null 2>&1 &&
  cmp -s <(awk '!/^#/ {$3 = $5 = ""; print}' "$1.dat") <(awk '!/^#/ {$3 = $5 = ""; print}' "$2.dat") &&
  cmp -s <(grep -v CPU "$1.tex") <(grep -v CPU "$2.tex")
}
COLLIDE=(--config pipeline/config/smoke/collide.conf --piles "$T/piles.h5" --pile 0
         --projectiles "$T/proj.h5" --projectile 1 --speed 2 --angle 10 --seed 3 --set run.t_end=1e-5
         --set speed.freeze=false --set speed.quiet_ke=0)
kill_at collide same_collision "0.2 0.6 1.1" -- $B/dustrim-collide "${COLLIDE[@]}" --frames 6 -o @OUT@
SM=pipeline/config/smoke
TRADEOFF=(--config $SM/tradeoff.conf --collide $SM/collide.conf --campaign $SM/campaign.conf
          --piles "$T/piles.h5" --projectiles "$T/proj.h5" --set "common=run.t_end=5e-8 model.dt_retries=0"
          --set high_aggregate_q=none) # the high-KE part: test_tradeoff_cli.sh
kill_at tradeoff same_tradeoff "0.2 0.6 1.2" -- $B/dustrim-tradeoff "${TRADEOFF[@]}" -o @OUT@ \
  --table @OUT@.dat --macros @OUT@.tex --cache @OUT@.cache
check "tradeoff: the reference cache after the kills equals an uninterrupted run's (cpu_s aside)" \
  '[ -s "$T/tradeoff-b.cache" ] && h5diff -q --exclude-path /collisions/cpu_s "$T/tradeoff-a.cache" "$T/tradeoff-b.cache" > /dev/null 2>&1'
$B/dustrim-testscene --config $SM/testscene.conf -o "$T/scene.h5" > /dev/null 2>&1
mkdir -p "$T/panels-a" "$T/panels-b" "$T/frames-a" "$T/frames-b"
kill_at panels same_bytes "0.05 0.2 0.4" -- $B/dustrim-render --config $SM/render.conf -o @OUT@ "$T/scene.h5"
kill_at frames same_bytes "0.05 0.15 0.3" -- $B/dustrim-render --sequence --config $SM/render.conf \
  -o @OUT@ "$T/scene.h5"
echo "# test_kill_resume.sh: $((kills + kills_total)) kills (campaign $kills; forest, grow, collide, tradeoff and render $kills_total)"
exit $fail
