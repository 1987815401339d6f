#!/usr/bin/env bash
# Stress: 100 m/s, the library's largest aggregate (6000 monomers, r_sigma
# 56 um) into the most porous and thinnest pile and into the densest and
# thickest one, at dt_factor 0.02 and 0.01 (tests/stress/extremes.sh).
# run.t_end = 0.3 us (the paper: 5 us): at 100 m/s the projectile goes 30 um
# into the pile in that time, the phase of the largest overlaps and the
# fastest grains; what follows is slower.  The dense pile has 28 944 grains:
# minutes.  Both piles must complete (issue 14).
set -u
. tests/stress/extremes.sh
stress_begin fast_aggregate
# Into the porous thin pile the engine refused this impact until issue 14
# (status 4: two projectile monomers, 3.89 and 0.51 um, crushed to 0.39 R_red
# by the paper's friction regularisation eta = 0.1 m/dt, which grows as the
# timestep shrinks; docs/engine.md, "The refused corner").  With the
# contact-time friction it completes (largest sampled overlap 0.15 R_red):
# both piles must finish with status 0 at the default timestep and at the
# reference's half of it, budgets closed.
for p in "porous_thin 1 0" "dense_thick 0 1"; do
  set -- $p
  unset EXTREME_REFUSE
  extreme_run "$T" "$1" $LIB/piles.h5 $LIB/projectiles.h5 100 $C \
    "$(printf "porosity_q = %s\nthickness_q = %s\nmonomer_q = none\naggregate_q = 1\nangle = 0\ncommon = run.t_end=3e-7" $2 $3)"
  check "$1: 100 m/s largest aggregate: exit 0" "[ $? -eq 0 ]"
  extreme_check "$T/$1.runs" 0.01 5e-16 4 5 0.02
done
exit $fail
