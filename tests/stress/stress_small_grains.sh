#!/usr/bin/env bash
# Stress: the smallest grains (0.5 um, the lower end of every pile's size
# distribution) under the largest projectiles: the 10 um monomer and the
# 6000-monomer aggregate (r_sigma 56 um), at 10 m/s into the most porous
# thin pile (the one whose small grains are least held), dt_factor 0.02 and
# 0.01 (tests/stress/extremes.sh).  run.t_end = 1 us: the projectile goes 10
# um into the pile.
set -u
. tests/stress/extremes.sh
stress_begin small_grains

extreme_run "$T" small_grains $LIB/piles.h5 $LIB/projectiles.h5 10 $C \
  "$(printf "porosity_q = 1\nthickness_q = 0\nmonomer_q = 1\naggregate_q = 1\nangle = 0\ncommon = run.t_end=1e-6")"
check "largest projectiles on the smallest grains: exit 0" "[ $? -eq 0 ]"
extreme_check "$T/small_grains.runs" 0.01 5e-16 4 5 0.02
exit $fail
