#!/usr/bin/env bash
# Stress: glancing 30 deg impacts (the campaign's largest angle) at 30 m/s of
# the median monomer and the median aggregate into a porous thin and a
# compact pile of at most 5000 grains, dt_factor 0.02 and 0.01
# (tests/stress/extremes.sh).  run.t_end = 1 us.
set -u
. tests/stress/extremes.sh
stress_begin glancing

extreme_run "$T" glancing30 $LIB/piles.h5 $LIB/projectiles.h5 30 $C \
  "$(printf "porosity_q = 0 1\nthickness_q = 0\nmax_pile_grains = 5000\nmonomer_q = 0.5\naggregate_q = 0.5\nangle = 30\ncommon = run.t_end=1e-6")"
check "glancing 30 deg: exit 0" "[ $? -eq 0 ]"
extreme_check "$T/glancing30.runs" 0.01 5e-16 4 5 0.02
exit $fail
