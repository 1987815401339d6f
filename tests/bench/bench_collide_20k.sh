#!/usr/bin/env bash
# The collision engine benchmark (bench_collide.sh) on the second
# scene size: a porous BPD pile of about 20 000 grains (the same 0.5-10 um
# power law and 50 um radius, so a thicker pile), 1000 steps at 10 m/s.
set -eu
BENCH_GRAINS=20000 BENCH_STEPS=${BENCH_STEPS:-1000} exec bash tests/bench/bench_collide.sh
