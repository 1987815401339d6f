#!/usr/bin/env bash
# Stress: 0.01 m/s monomers (the smallest, the median and the largest of
# the library) into the most porous thin pile, at dt_factor 0.02 and 0.01
# (tests/stress/extremes.sh).  The projectile starts 1 nm above the pile
# (projectile.gap; the default 0.1 um would take 10 us at 0.01 m/s) and
# run.t_end = 1 us: many contact times of even the largest monomer, enough
# to stick or rebound.
set -u
. tests/stress/extremes.sh
stress_begin slow_monomer

extreme_run "$T" slow001 $LIB/piles.h5 $LIB/projectiles.h5 0.01 $C \
  "$(printf "porosity_q = 1\nthickness_q = 0\nmonomer_q = 0 0.5 1\naggregate_q = none\nangle = 0\ncommon = run.t_end=1e-6 projectile.gap=1e-9")"
check "0.01 m/s monomers: exit 0" "[ $? -eq 0 ]"
extreme_check "$T/slow001.runs" 0.01 5e-16 4 5 0.02
exit $fail
