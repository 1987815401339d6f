#!/usr/bin/env bash
# Check that the Debian packages dustrim builds and runs with are installed.
# As root, install what is missing with apt-get; otherwise print the one line
# to run and exit 2.  Usage: pipeline/deps.sh [--list] [base|tex|check|peers] ...
# --list prints the sets' packages, one a line, and checks nothing (the tests
# and check-fresh read the lists from here, never from a copy).
set -u
list=0
[ "${1:-}" = --list ] && { list=1; shift; }
declare -A sets
sets[base]="gcc make libgsl-dev libhdf5-dev hdf5-tools libosmesa6-dev libpng-dev gnuplot-nox fonts-liberation pkg-config"
# lmodern is only a recommendation of texlive-base, and apt-get below does
# not install recommendations: the paper's \usepackage{lmodern} needs it named.
# tests/test_deps_complete.sh maps every \usepackage and pkg-config module to
# its Debian package and checks that it is listed here.
sets[tex]="texlive-latex-base texlive-latex-recommended texlive-fonts-recommended lmodern poppler-utils"
# What the tests run beyond the build: pgrep and ps (test_pipeline.sh finds
# the stage it kills) and git (it checks that make clean keeps tracked files).
sets[check]="procps git"
sets[peers]="lammps python3-sklearn hyperfine"
want=""
for s in "${@:-base}"; do
  [ -n "${sets[$s]:-}" ] || { echo "deps.sh: unknown package set '$s' (base, tex, check, peers)" >&2; exit 2; }
  want="$want ${sets[$s]}"
done
[ $list = 1 ] && { printf '%s\n' $want; exit 0; }
# DUSTRIM_DEPS_EXTRA adds packages to the check (tests/test_deps.sh uses it
# to exercise the path for a missing package).
want="$want ${DUSTRIM_DEPS_EXTRA:-}"
missing=""
for p in $want; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
  echo "deps.sh: installing:$missing" >&2
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing; } >&2 || {
    echo "deps.sh: apt-get failed installing:$missing" >&2; exit 2; }
  exit 0
fi
echo "deps.sh: missing Debian packages. Run:" >&2
echo "  sudo apt-get install -y$missing" >&2
exit 2
