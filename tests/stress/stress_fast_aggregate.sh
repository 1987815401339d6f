#!/usr/bin/env bash
# Stress: 100 m/s, the library's largest aggregate (6000 monomers, r_sigma
# 56 um) into the most porous and thinnest pile and into the densest and
# thickest one, at dt_factor 0.02 and 0.01 (tests/stress/extremes.sh).
# run.t_end = 0.3 us (the paper: 5 us): at 100 m/s the projectile goes 30 um
# into the pile in that time, the phase of the largest overlaps and the
# fastest grains; what follows is slower.  The dense pile has 28 944 grains:
# minutes.
set -u
. tests/stress/extremes.sh
stress_begin fast_aggregate
# Into the porous thin pile the engine refuses this impact: status 4, an
# overlap above model.overlap_max (Hertz out of its range; docs/engine.md,
# "Adapting the timestep, refusing the rest", which also records the one-off
# measurement that the stop persists down to 1/16 of the default timestep;
# overlap stops are not retried).  This script checks that refusal at the
# default timestep and at the reference's half of it.
for p in "porous_thin 1 0 4" "dense_thick 0 1 -"; do
  set -- $p
  if [ "$4" = - ]; then unset EXTREME_REFUSE; else EXTREME_REFUSE=$4; fi
  extreme_run "$T" "$1" $LIB/piles.h5 $LIB/projectiles.h5 100 $C \
    "$(printf "porosity_q = %s\nthickness_q = %s\nmonomer_q = none\naggregate_q = 1\nangle = 0\ncommon = run.t_end=3e-7" $2 $3)"
  check "$1: 100 m/s largest aggregate: exit 0" "[ $? -eq 0 ]"
  extreme_check "$T/$1.runs" 0.01 5e-16 4 5 0.02
done
exit $fail
