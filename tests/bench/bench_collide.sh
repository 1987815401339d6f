#!/usr/bin/env bash
# Collision engine benchmark (make bench): a porous BPD pile of ~5000 grains
# (0.5-10 um, n(r) ~ r^-3.5, 50 um radius) hit by a 7-monomer projectile at
# 10 m/s, a fixed number of steps.  Prints dustrim's particle-steps per second,
# ns per particle-step per core, peak memory, the cost of a full 5 us
# collision; the same scene, model and timestep with LAMMPS pair_style
# granular on one core, and the ratio; two single-threaded runs side by side
# (the second core's ceiling) and the 2-thread speed-up against it.
set -eu
ROOT=$PWD
# Threads wait passively at barriers: on a machine shared with other jobs,
# spinning threads lose whole scheduler slices (measured: 30x slower).
export OMP_WAIT_POLICY=passive
N=${BENCH_GRAINS:-5000}
B=build/bench/n$N
mkdir -p "$B"
STEPS=${BENCH_STEPS:-3000}
BIN=build/bin
$BIN/dustrim-benchscene --set n=$N -o "$B/piles.h5" --projectiles-out "$B/proj.h5" | sed 's/^/# /'
args=(--piles "$B/piles.h5" --pile 0 --projectiles "$B/proj.h5" --projectile 1 --speed 10
      --angle 0 --seed 1)
attr() { h5dump -a "/$2" "$1" | awk '/\(0\)/ {print $2; exit}'; }
# the timestep of the rule at 10 m/s
OMP_NUM_THREADS=1 $BIN/dustrim-collide "${args[@]}" -o "$B/probe.h5" --set t_end=1e-10
DT=$(attr "$B/probe.h5" dt)
TEND=$(awk -v d="$DT" -v s="$STEPS" 'BEGIN {printf "%.10g", d * s}')
run() { # $1 threads, $2 output
  OMP_NUM_THREADS=$1 /usr/bin/time -v $BIN/dustrim-collide "${args[@]}" -o "$2" \
    --set dt="$DT" --set t_end="$TEND" 2> "$2.time"
}
# best of REPS runs (the machine is shared: the minimum is the least disturbed)
REPS=${BENCH_REPS:-3}
W1=""
for rep in $(seq "$REPS"); do
  run 1 "$B/rep.h5"
  w=$(attr "$B/rep.h5" wall_s)
  if [ -z "$W1" ] || awk -v a="$w" -v b="$W1" 'BEGIN {exit !(a < b)}'; then
    W1=$w
    mv "$B/rep.h5" "$B/one.h5"
    mv "$B/rep.h5.time" "$B/one.h5.time"
  fi
done
NG=$(attr "$B/one.h5" n_grains)
S1=$(attr "$B/one.h5" steps)
MEM=$(awk '/Maximum resident/ {print $6}' "$B/one.h5.time")
R1=$(awk -v n="$NG" -v s="$S1" -v w="$W1" 'BEGIN {printf "%.4g", n * s / w}')
echo "dustrim 1 thread (best of $REPS): $NG grains x $S1 steps (dt $DT s) in $W1 s: $R1 particle-steps/s," \
     "$(awk -v r="$R1" 'BEGIN {printf "%.1f", 1e9 / r}') ns per particle-step per core," \
     "peak memory $MEM kB"
echo "cost of one full 5 us collision: $(awk -v w="$W1" -v s="$S1" -v d="$DT" \
     'BEGIN {printf "%.3g s (%.0f steps)", w / s * 5e-6 / d, 5e-6 / d}') on one core"
# LAMMPS, same scene (the collision file's initial state), model and timestep
LMP=$(command -v lmp || true)
if [ -n "$LMP" ]; then
  $BIN/dustrim-benchscene --from-collision "$B/one.h5" --lammps "$B/scene"
  SKIN=$(awk -v r=0.5e-6 'BEGIN {printf "%.6g", 0.3 * r}')
  best=""
  for style in bin multi; do
    LT=""
    for rep in $(seq "$REPS"); do
      (cd "$B" && OMP_NUM_THREADS=1 "$LMP" -in "$ROOT/tests/bench/lammps_collide.in" -var scene scene \
         -var dt "$DT" -var steps "$STEPS" -var skin "$SKIN" -var nstyle $style -log none \
         -screen lammps-$style.out > /dev/null 2>&1) || { echo "# lammps ($style) failed"; break; }
      t=$(awk '/^Loop time/ {print $4}' "$B/lammps-$style.out")
      if [ -z "$LT" ] || awk -v a="$t" -v b="$LT" 'BEGIN {exit !(a < b)}'; then LT=$t; fi
    done
    [ -n "$LT" ] || continue
    LR=$(awk -v n="$NG" -v s="$STEPS" -v w="$LT" 'BEGIN {printf "%.4g", n * s / w}')
    echo "LAMMPS (neighbor $style, best of $REPS) 1 core: $STEPS steps in $LT s: $LR particle-steps/s"
    if [ -z "$best" ] || awk -v a="$LR" -v b="$best" 'BEGIN {exit !(a > b)}'; then best=$LR; fi
  done
  [ -n "$best" ] && echo "ratio dustrim / best LAMMPS (one core each): $(awk -v a="$R1" -v b="$best" 'BEGIN {printf "%.2f", a / b}')"
else
  echo "LAMMPS (lmp) not found: the comparison with LAMMPS is skipped; install it with: apt-get install lammps" | tee /dev/stderr
fi
# two independent single-threaded runs side by side, then 2 threads
run 1 "$B/sa.h5" & p1=$!
run 1 "$B/sb.h5" & p2=$!
wait $p1 $p2
WA=$(attr "$B/sa.h5" wall_s); WB=$(attr "$B/sb.h5" wall_s)
CEIL=$(awk -v a="$WA" -v b="$WB" -v w="$W1" 'BEGIN {printf "%.2f", w / a + w / b}')
echo "two single-threaded runs side by side: $WA s and $WB s (ceiling of 2 cores: ${CEIL}x one)"
run 2 "$B/two.h5"
W2=$(attr "$B/two.h5" wall_s)
cmp -s <(h5dump -d /final/position "$B/one.h5" | tail -n +2) <(h5dump -d /final/position "$B/two.h5" | tail -n +2) \
  && same="bit-identical to 1 thread" || same="DIFFERS from 1 thread"
echo "dustrim 2 threads (OMP_WAIT_POLICY=passive): $W2 s: speed-up $(awk -v a="$W1" -v b="$W2" 'BEGIN {printf "%.2f", a / b}')x" \
     "against the ceiling ${CEIL}x; final state $same"
# libgomp's own policy (OMP_WAIT_POLICY unset): a thread spins a while at a
# barrier, then sleeps.  Passive sleeps at once, and the engine's three
# barriers per step then each cost a wake-up; the default policy is the one
# to use for a single collision on an otherwise idle machine (the campaign's
# shards are single-threaded, docs/engine.md "Two threads").
W3=""
for rep in $(seq "$REPS"); do
  env -u OMP_WAIT_POLICY OMP_NUM_THREADS=2 $BIN/dustrim-collide "${args[@]}" -o "$B/two-default.h5" \
    --set dt="$DT" --set t_end="$TEND"
  w=$(attr "$B/two-default.h5" wall_s)
  if [ -z "$W3" ] || awk -v a="$w" -v b="$W3" 'BEGIN {exit !(a < b)}'; then W3=$w; fi
done
S3=$(awk -v a="$W1" -v b="$W3" 'BEGIN {printf "%.2f", a / b}')
cmp -s <(h5dump -d /final/position "$B/one.h5" | tail -n +2) \
  <(h5dump -d /final/position "$B/two-default.h5" | tail -n +2) || echo "# 2 threads (policy unset): final state DIFFERS from 1 thread"
echo "dustrim 2 threads (OMP_WAIT_POLICY unset, best of $REPS): $W3 s: speed-up ${S3}x," \
     "$(awk -v s="$S3" -v c="$CEIL" 'BEGIN {printf "%.2f", s / c}') of the ceiling ${CEIL}x"
# Time to solution: the whole 5 us collision of the same scene at the default
# run's settings (active set, re-freezing, quiet stop: docs/engine.md) against
# LAMMPS, which integrates every grain at every step (its 5 us cost is its
# measured rate times the scene's grains times the steps of 5 us).
OMP_NUM_THREADS=1 $BIN/dustrim-collide "${args[@]}" --config pipeline/config/default/collide.conf \
  -o "$B/full.h5"
WF=$(attr "$B/full.h5" wall_s); PF=$(attr "$B/full.h5" particle_steps); NF=$(attr "$B/full.h5" steps)
echo "dustrim, default run settings, the whole 5 us on one core: $WF s ($NF steps, $PF particle-steps)"
if [ -n "${best:-}" ]; then
  LF=$(awk -v n="$NG" -v r="$best" -v d="$DT" 'BEGIN {printf "%.4g", n * 5e-6 / d / r}')
  echo "LAMMPS, the whole 5 us at its measured rate: $LF s; time to solution dustrim / LAMMPS:" \
       "$(awk -v a="$LF" -v b="$WF" 'BEGIN {printf "%.1f", a / b}')x faster"
fi
