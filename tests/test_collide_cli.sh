#!/usr/bin/env bash
# dustrim-collide from the command line: the two-body line, one collision
# written per docs/data.md, and every input error -> exit 2 with one line.
set -u
P=build/bin/dustrim-collide
T=$(mktemp -d /tmp/dustrim-collide-cli.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

line=$($P --two-body --radius 1e-6 --speed 1 --set law=hertz)
check "two-body prints restitution=E stuck=0|1 contact_time=T max_overlap=D" \
  '[[ "$line" =~ ^restitution=[0-9.e+-]+\ stuck=[01]\ contact_time=[0-9.e+-]+\ max_overlap=[0-9.e+-]+$ ]]'
check "two-body elastic restitution is 1" '[[ "$line" == restitution=1.0000* ]]'
line=$($P --two-body --radius 1e-6 --speed 0.01)
check "two-body paper law: a 0.01 m/s monomer sticks" '[[ "$line" == *"stuck=1"* ]]'
line=$($P --two-body --radius 1e-6 --radius2 2e-6 --speed 5 --set Y=7e9 --set law=hertz_damped)
check "--radius2 and material --set work" '[[ "$line" == *"stuck=0"* ]]'

build/bin/dustrim-benchscene --set n=150 --set pile_radius=10e-6 --set rmax=2e-6 \
  -o "$T/piles.h5" --projectiles-out "$T/proj.h5" > /dev/null
args=(--piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 1 --speed 5
      --angle 20 --seed 3)
$P "${args[@]}" --config pipeline/config/smoke/collide.conf --set t_end=2e-8 --frames -o "$T/c.h5"
check "one collision runs (exit 0)" '[ $? -eq 0 ] && [ -f "$T/c.h5" ] && ! compgen -G "$T/c.h5.tmp*" >/dev/null'
dump=$(h5dump -n "$T/c.h5")
for obj in /grains/radius /grains/mass /grains/origin /grains/initial_position /final/position \
  /final/velocity /final/omega /frames/first_contact/position /frames/mid/velocity \
  /frames/end/position /diagnostics/time /diagnostics/diss_slide /diagnostics/max_overlap_ratio \
  /diagnostics/contacts /collisions/status /collisions/energy_error /grains/dropped; do
  check "collision file has $obj" '[[ "$dump" == *" $obj"* ]]'
done
schema=$(h5dump -a /schema "$T/c.h5" | grep -o '"dustrim-collision"')
check "schema attribute is dustrim-collision" '[ "$schema" = "\"dustrim-collision\"" ]'
fcz=$(h5dump -a /first_contact_z "$T/c.h5" | awk '/\(0\)/ {print $2}')
check "first-contact point recorded ($fcz m)" '[[ "$fcz" != "nan" && -n "$fcz" ]]'
tst=$(h5dump -a /t_stop "$T/c.h5" | awk '/\(0\)/ {print $2}')
check "run end time t_stop recorded ($tst s, t_end 2e-8 s)" 'awk -v t="$tst" "BEGIN {exit !(t >= 2e-8 && t < 2.01e-8)}"'

# pile.seat: a library pile (contacts deposited at delta = 0) seated at
# delta_eq is in equilibrium: left alone (the projectile lands far off on the
# chondrule) it stays at rest with every deposit contact active, while the
# unseated pile starts to move (its delta > 0 contacts snap into their wells).
# Seated to pile.seat_res = 1e-3 of delta_eq, the pile keeps about 1e-8 of the
# unseated kinetic energy (2.5e-23 J against 7.6e-15 J when written).
build/bin/dustrim-pile --config pipeline/config/smoke/pile.conf --set library.count=1 \
  -o "$T/lib.h5" 2> /dev/null
build/bin/dustrim-agg --config pipeline/config/smoke/agg.conf -o "$T/agg.h5" 2> /dev/null
far=(--piles "$T/lib.h5" --pile 0 --projectiles "$T/agg.h5" --projectile 0 --speed 1 --angle 0
     --seed 1 --impact-x 200e-6 --impact-y 0 --set run.t_end=1e-7)
$P "${far[@]}" --set pile.seat=true -o "$T/seat1.h5" && $P "${far[@]}" -o "$T/seat0.h5"
last() { h5dump -w 0 -d "/diagnostics/$2" "$1" | awk -F'[:,]' '/\(0\)/ {print $(NF - 1); exit}'; }
first() { h5dump -w 0 -d "/diagnostics/$2" "$1" | awk -F'[:,]' '/\(0\)/ {print $2; exit}'; }
ke1=$(last "$T/seat1.h5" ekin_trans); ke0=$(last "$T/seat0.h5" ekin_trans)
c1=$(first "$T/seat1.h5" contacts); c0=$(first "$T/seat0.h5" contacts)
ng=$(h5dump -d /piles/count "$T/lib.h5" | awk -F'[:,]' '/\(0\)/ {print $2; exit}')
check "pile.seat: the seated pile stays at rest (KE $ke1 J after 0.1 us; unseated $ke0 J)" \
  'awk -v a="$ke1" -v b="$ke0" "BEGIN {exit !(a < 1e-21 && a < 1e-7 * b && b > 1e-16)}"'
check "pile.seat: every deposit contact is active ($c1 contacts for $ng grains; unseated $c0)" \
  'awk -v a="$c1" -v b="$c0" -v n="$ng" "BEGIN {exit !(a >= n && b < a)}"'

# A seated pile left alone for 5 us with every grain integrated (no freezing,
# no far grains dropped, no quiet stop, no re-freezing; the projectile aimed
# 1 cm away never arrives) loses no grain, displaces none and has none
# unlinked before (issue 13: the compact bam2 piles used to shed 5-19 grains
# at 1-6 cm/s, relaxing from the contacts the old seating had opened).  The
# smoke library's bam2 pile (1137 grains), the default run's collide.conf;
# the record comes from dustrim-collide's own outcome analysis.
build/bin/dustrim-pile --config pipeline/config/smoke/pile.conf --set library.count=3 \
  -o "$T/lib3.h5" 2> /dev/null
$P --config pipeline/config/default/collide.conf --piles "$T/lib3.h5" --pile 2 \
  --projectiles "$T/agg.h5" --projectile 0 --speed 0.01 --angle 0 --seed 1 --impact-x 1e-2 \
  --impact-y 0 --set speed.freeze=false --set speed.drop_radius=0 --set speed.quiet_ke=0 \
  --set speed.sleep_fraction=0 --set run.t_end=5e-6 -o "$T/alone.h5" 2> /dev/null
col() { h5dump -A 0 -d "/collisions/$2" "$1" | awk -F'[:,]' '/\(0\)/ {gsub(/ /, ""); print $2; exit}'; }
al=$(col "$T/alone.h5" lost_pile); ao=$(col "$T/alone.h5" loose_pile); ad=$(col "$T/alone.h5" displaced_pile)
at=$(col "$T/alone.h5" t_stop); an=$(col "$T/alone.h5" pile_count)
check "a seated bam2 pile left alone 5 us, every grain integrated: lost $al, loose $ao, displaced $ad of $an (t_stop $at s)" \
  '[ "$al" = 0 ] && [ "$ao" = 0 ] && [ "$ad" = 0 ] && [ "$an" = 1137 ] && awk -v t="$at" "BEGIN {exit !(t >= 5e-6)}"'

expect2() { # $1 what, $2 message fragment, rest: command
  local what=$1 frag=$2
  shift 2
  local out rc
  out=$("$@" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -eq 2 ] && [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] && [[ "$out" == *"$frag"* ]]; then
    ok "$what -> exit 2: $out"
  else
    bad "$what -> want exit 2 and '$frag', got $rc: $out"
  fi
}
expect2 "unknown --set key" "unknown or ambiguous key" $P --two-body --radius 1e-6 --speed 1 --set bogus=1
expect2 "bad --set value" "not a finite number" $P --two-body --radius 1e-6 --speed 1 --set Y=abc
expect2 "out-of-range --set value" "outside the allowed range" $P --two-body --radius 1e-6 --speed 1 --set nu=0.7
expect2 "stiffness factor above 1" "outside the allowed range" $P --two-body --radius 1e-6 --speed 1 --set speed.stiffness=2
expect2 "negative quiet_ke" "outside the allowed range" $P --two-body --radius 1e-6 --speed 1 --set speed.quiet_ke=-1
expect2 "unknown law" "not one of" $P --two-body --radius 1e-6 --speed 1 --set law=lj
expect2 "Hertz range above the overlap stop" "model.overlap_hertz = 0.7 must not exceed model.overlap_max = 0.6" $P --two-body --radius 1e-6 --speed 1 --set model.overlap_hertz=0.7
expect2 "missing --radius" "--radius" $P --two-body --speed 1
expect2 "sleep speed not below the wake speed" "speed.sleep_fraction = 0.01 must be below speed.wake_fraction" $P --two-body --radius 1e-6 --speed 1 --set speed.sleep_fraction=0.01
expect2 "missing pile file" "$T/none.h5" $P --piles "$T/none.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 0 --speed 1 --angle 0 --seed 1 -o "$T/x.h5"
expect2 "missing material file" "nomat.conf" $P --two-body --radius 1e-6 --speed 1 --set material=$T/nomat.conf
expect2 "sleep window shorter than 10 steps" "speed.sleep_window" $P --piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 0 --speed 1 --angle 0 --seed 1 -o "$T/x.h5" --set speed.wake_fraction=1e-2 --set speed.sleep_fraction=5e-3 --set speed.sleep_window=1e-12
expect2 "out-of-range pile index" "out of range" $P --piles "$T/piles.h5" --pile 5 --projectiles "$T/proj.h5" --projectile 0 --speed 1 --angle 0 --seed 1 -o "$T/x.h5"
expect2 "out-of-range projectile index" "out of range" $P --piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 9 --speed 1 --angle 0 --seed 1 -o "$T/x.h5"
expect2 "angle >= 90 degrees" "--angle" $P --piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 0 --speed 1 --angle 95 --seed 1 -o "$T/x.h5"
expect2 "missing -o" "-o" $P --piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 0 --speed 1 --angle 0 --seed 1
expect2 "unknown option" "unknown option" $P --frobnicate 1
expect2 "pile.seat with a law that has no equilibrium overlap" "pile.seat" $P "${far[@]}" \
  --set pile.seat=true --set law=jkr -o "$T/x.h5"
expect2 "bad config file key" "unknown key" $P --two-body --radius 1e-6 --speed 1 --config <(printf '[run]\nbogus = 1\n')
check "no output left behind by failures" '[ ! -e "$T/x.h5" ] && ! compgen -G "$T/x.h5.tmp*" >/dev/null'
# a safety stop with the retries off: exit 1, one line, nothing written
out=$($P "${args[@]}" --set t_end=2e-8 --set dt=5e-10 --set dt_retries=0 -o "$T/y.h5" 2>&1)
rc=$?
check "timestep safety stop (dt_retries 0) -> exit 1, one line, nothing written ($out)" \
  '[ $rc -eq 1 ] && [ ! -e "$T/y.h5" ] && [[ "$out" == *timestep* ]] && [ "$(printf "%s\n" "$out" | wc -l)" = 1 ]'
# the same run adapts by default: 5e-10 s stops, 2.5e-10 s stops, 1.25e-10 s
# (below 0.1 of the 1.29e-9 s contact time) runs; two notes, the cost of all
# three attempts in the record
out=$($P "${args[@]}" --set t_end=2e-8 --set dt=5e-10 -o "$T/y.h5" 2>&1)
rc=$?
a1() { h5dump -a "/$1" "$T/y.h5" 2>/dev/null | awk '/\(0\)/ {print $2; exit}'; }
check "the timestep adapts (model.dt_retries 2): exit 0, retries 2, dt 1.25e-10 s from 5e-10 s, two notes" \
  '[ $rc -eq 0 ] && [ "$(a1 retries)" = 2 ] && [ "$(a1 dt)" = 1.25e-10 ] && [ "$(a1 dt_first)" = 5e-10 ] &&
   [ "$(printf "%s\n" "$out" | grep -c "rerunning at dt / 2")" = 2 ]'
rec=$(h5dump -d /collisions/retries "$T/y.h5" 2>/dev/null | awk '/\(0\)/ {print $2; exit}')
ps=$(a1 particle_steps); st=$(a1 steps); ng=$(a1 n_grains)
check "the record says retries 2 and counts the particle-steps of every attempt ($ps > $st steps x $ng grains)" \
  '[ "$rec" = 2 ] && awk -v p="$ps" -v s="$st" -v g="$ng" "BEGIN {exit !(p > 1.4 * s * g)}"'
# a run that still stops after the last retry: exit 1, nothing written
out=$($P "${args[@]}" --set t_end=2e-8 --set dt=5e-9 -o "$T/y2.h5" 2>&1)
rc=$?
check "a run that stops at every retry -> exit 1, nothing written" \
  '[ $rc -eq 1 ] && [ ! -e "$T/y2.h5" ] && [[ "$(printf "%s\n" "$out" | tail -1)" == *"safety stop (status "*"nothing written"* ]]'
exit $fail
