#!/usr/bin/env bash
# Every file the build, the tests and the paper use comes from a Debian
# package that pipeline/deps.sh installs (or one they depend on, or one every
# Debian system has).  A machine that already holds a package hides a gap in
# the list; this test does not rely on the machine: it asks dpkg which package
# owns each file that is used and checks that package against the lists.
#  - every \usepackage of paper/*.tex (through kpsewhich),
#  - every pkg-config module the Makefile builds with (its .pc file),
#  - every shared library a stage program links (through ldd),
#  - every external command the pipeline, figures and tests run.
set -u
n=0; fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=1; fi; }
listed=$(pipeline/deps.sh --list base tex check)
# What the listed packages pull in (hard dependencies only: apt-get runs
# with --no-install-recommends), plus what Debian marks essential or required.
closure=$( { echo "$listed"; apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts \
    --no-breaks --no-replaces --no-enhances $listed 2>/dev/null | sed -n 's/^ *\(Pre\)\{0,1\}Depends: //p' \
    | tr -d '<>'; } | sed 's/:any$//' | sort -u)
covered() {  # covered PACKAGE: listed, pulled in, or on every system
  local p=${1%%:*}
  echo "$closure" | grep -qx -- "$p" && return 0
  case $(dpkg-query -W -f='${Essential} ${Priority}' "$p" 2>/dev/null) in
    yes*|*required) return 0;;
  esac
  return 1
}
# owner FILE: the package that installed FILE.  Debian 12 merges /lib and /bin
# into /usr, while dpkg may know a file by either name: try both.
owner() {
  local f r; f=$(readlink -f "$1")
  for r in "$f" "${f#/usr}" "$1"; do
    dpkg -S "$r" 2>/dev/null | head -1 | cut -d: -f1 | grep . && return 0
  done
  return 1
}

# The paper's packages.
for sty in $(sed -n 's/^\\usepackage\(\[[^]]*\]\)\{0,1\}{\([^}]*\)}.*/\2/p' paper/*.tex | tr ',' '\n' | sort -u); do
  f=$(kpsewhich "$sty.sty")
  if [ -z "$f" ]; then ok 1 "\\usepackage{$sty}: no $sty.sty is installed (pipeline/deps.sh tex)"; continue; fi
  p=$(owner "$f"); echo "$listed" | grep -qx -- "$p"
  ok $? "\\usepackage{$sty} comes from $p, which deps.sh names"
done
# The libraries the Makefile compiles against.
for m in $(make -s --no-print-directory --eval 'deps-pkgs: ; @echo $(PKGS)' deps-pkgs); do
  pc=$(pkg-config --variable=pcfiledir "$m" 2>/dev/null)/$m.pc
  p=$(owner "$pc"); [ -n "$p" ] && echo "$listed" | grep -qx -- "$p"
  ok $? "pkg-config module $m comes from ${p:-no package}, which deps.sh names"
done
# The shared libraries the programs link.
libs=$(for b in build/bin/dustrim-*; do ldd "$b"; done | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u)
[ -n "$libs" ]; ok $? "the programs are built and link shared libraries"
for l in $libs; do
  p=$(owner "$l"); [ -n "$p" ] && covered "$p"
  ok $? "$(basename "$l") comes from ${p:-no package}, installed by deps.sh's packages"
done
# The commands: the pipeline's recipes, the figures' and the tests' scripts.
# (the tests' commands: grep -ohw over tests/*.sh lists them; those of
# coreutils, grep, sed, findutils, diffutils and util-linux are essential)
for c in gcc make pkg-config gnuplot pdflatex bibtex pdftoppm pdffonts h5dump awk sed cmp diff \
         sha256sum setpriv od mountpoint pgrep ps git xargs find; do
  f=$(command -v "$c") || { ok 1 "command $c is installed"; continue; }
  p=$(owner "$f"); [ -n "$p" ] && covered "$p"
  ok $? "command $c comes from ${p:-no package}, installed by deps.sh's packages"
done
echo "1..$n"
exit $fail
