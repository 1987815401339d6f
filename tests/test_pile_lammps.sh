#!/usr/bin/env bash
# dustrim-pile --from-lammps: a LAMMPS data file of atom_style sphere becomes
# a one-pile library (known positions, radii, masses after the unit
# conversion, image-flag unwrapping and the sort by atom ID), a data file
# written for LAMMPS by dustrim-benchscene reads back grain for grain, and
# every malformed file stops with exit 2, one line, nothing written.
set -u
P=build/bin/dustrim-pile
T=$(mktemp -d /tmp/dustrim-lammps.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
close() { awk -v a="$1" -v b="$2" 'BEGIN {d = a - b; if (d < 0) d = -d; s = b < 0 ? -b : b; exit !(d <= 1e-9 * s + 1e-30)}'; }
# h5 PATH DATASET ROW: the row's values of a dataset, space separated
h5() { h5dump -m %.17g -d "$2" -y -w 0 "$1" | awk '/DATA \{/ {d = 1; next} d && /\}/ {exit} d' | tr -d ',' | tr -s ' \n' ' ' | awk -v r="$3" -v w="$4" '{for (i = r * w + 1; i <= r * w + w; i++) printf "%s%s", $i, (i < r * w + w ? " " : "")}'; }
h5attr() { h5dump -a "$2" "$1" | awk '/\(0\)/ {print $2; exit}'; }

# micro units: um and pg/um^3 (= 1000 kg/m^3).  Box centre (10, 5) um, zlo 0.
cat > "$T/pile.data" <<'DATA'
LAMMPS data file via write_data, version 2Aug2023, timestep = 0, units = micro

4 atoms
1 atom types

0 20 xlo xhi
0 10 ylo yhi
0 30 zlo zhi

Atoms # sphere

3 1 2.0 1.0 12 5 3 0 0 0
1 1 2.0 1.0 10 5 1 0 0 0
4 1 4.0 1.0 -5 5 5 1 0 0
2 1 2.0 1.0 8 5 1 0 0 0

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
3 0 0 0 0 0 0
4 0 0 0 0 0 0
DATA
err=$($P --from-lammps "$T/pile.data" --lammps-units micro -o "$T/p.h5" 2>&1)
check "imports a 4-atom micro-units file (exit 0): $err" '[ $? -eq 0 ] && [ -f "$T/p.h5" ]'
check "schema dustrim-piles" '[ "$(h5dump -a /schema "$T/p.h5" | grep -o dustrim-piles)" = dustrim-piles ]'
r0=$(h5 "$T/p.h5" /grains/position 0 3); r3=$(h5 "$T/p.h5" /grains/position 3 3)
read -r ax ay az <<< "$r0"; read -r bx by bz <<< "$r3"
check "atom 1 first, moved to the pile frame: (0, 0, 1) um ($r0)" \
  'close "$ax" 0 && close "$ay" 0 && close "$az" 1e-6'
check "atom 4 last, unwrapped by its image flag: (5, 0, 5) um ($r3)" \
  'close "$bx" 5e-6 && close "$by" 0 && close "$bz" 5e-6'
rad=$(h5 "$T/p.h5" /grains/radius 0 4); read -r q0 q1 q2 q3 <<< "$rad"
check "radii are half the diameters, in m ($rad)" 'close "$q0" 1e-6 && close "$q1" 1e-6 && close "$q3" 2e-6'
m0=$(h5 "$T/p.h5" /grains/mass 0 1); m3=$(h5 "$T/p.h5" /grains/mass 3 1)
check "mass 4/3 pi r^3 rho with rho = 1000 kg/m^3 ($m0, $m3 kg)" \
  'close "$m0" 4.18879020479e-15 && close "$m3" 3.35103216383e-14'
check "density attribute 1000 kg/m^3" 'close "$(h5attr "$T/p.h5" /density)" 1000'
check "pile radius: half the smaller x-y extent, 5 um" 'close "$(h5attr "$T/p.h5" /pile_radius)" 5e-6'
th=$(h5 "$T/p.h5" /piles/thickness 0 1); po=$(h5 "$T/p.h5" /piles/porosity 0 1)
check "thickness and porosity measured ($th m, $po)" \
  'awk -v t="$th" -v p="$po" "BEGIN {exit !(t > 2e-6 && t < 7e-6 && p > 0 && p < 1)}"'
check "method code 5, named 'imported'" \
  '[ "$(h5 "$T/p.h5" /piles/method 0 1)" = 5 ] && h5dump -a /piles/method/codes "$T/p.h5" | grep -q "5 imported"'
check "inputs name the data file and its units" 'h5dump -a /inputs "$T/p.h5" | grep -q "pile.data (LAMMPS data, units micro)"'
# si is the default; the same file read as si is a million times larger
$P --from-lammps "$T/pile.data" -o "$T/si.h5" 2> /dev/null
check "default units si: the pile radius is 5 m" 'close "$(h5attr "$T/si.h5" /pile_radius)" 5'

# A data file dustrim-benchscene writes for LAMMPS reads back grain for grain.
build/bin/dustrim-benchscene --set n=60 --set pile_radius=8e-6 --set rmax=2e-6 \
  -o "$T/bp.h5" --projectiles-out "$T/bq.h5" > /dev/null
build/bin/dustrim-collide --piles "$T/bp.h5" --pile 0 --projectiles "$T/bq.h5" --projectile 0 \
  --speed 5 --angle 0 --seed 1 --set t_end=1e-9 -o "$T/c.h5" 2> /dev/null
build/bin/dustrim-benchscene --from-collision "$T/c.h5" --lammps "$T/scene" > /dev/null 2>&1
$P --from-lammps "$T/scene.data" -o "$T/rt.h5" 2> /dev/null
ng=$(h5attr "$T/c.h5" /n_grains)
nrt=$(h5dump -H -d /grains/radius "$T/rt.h5" | grep -o 'SIMPLE { ( [0-9]*' | grep -o '[0-9]*$')
check "benchscene's LAMMPS scene: all $ng grains back ($nrt)" '[ -n "$ng" ] && [ "$ng" = "$nrt" ]'
check "radius of grain 7 as in the collision file" 'close "$(h5 "$T/rt.h5" /grains/radius 7 1)" "$(h5 "$T/c.h5" /grains/radius 7 1)"'

# Errors: exit 2, one line naming the file (and line), no output file.
expect2() { # what pattern file-contents
  printf '%b' "$3" > "$T/bad.data"
  rm -f "$T/bad.h5"
  local out rc
  out=$($P --from-lammps "$T/bad.data" -o "$T/bad.h5" 2>&1); rc=$?
  if [ $rc -eq 2 ] && [ "$(printf '%s\n' "$out" | wc -l)" = 1 ] && [[ "$out" == *"$2"* ]] && \
     [ ! -e "$T/bad.h5" ] && [ ! -e "$T/bad.h5.tmp" ]; then ok "$1: $out"
  else bad "$1: rc $rc: $out"; fi
}
H='t\n\n2 atoms\n1 atom types\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\n'
expect2 "another atom style" "bad.data:9: atom_style 'atomic', expected sphere" "${H}Atoms # atomic\n\n1 1 0.5 0.5 0.5\n"
expect2 "fewer atoms than the header says" "1 Atoms lines, the header says 2 atoms" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5 0.5\n"
expect2 "more atoms than the header says" "more Atoms lines than the 2 atoms" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5 0.5\n2 1 0.2 1 0.5 0.5 0.5\n3 1 0.2 1 0.5 0.5 0.5\n"
expect2 "a point particle (diameter 0)" "bad.data:12: atom 2: diameter 0 and density 1" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5 0.5\n2 1 0 1 0.5 0.5 0.5\n"
expect2 "a short atom line" "bad.data:11: an atom_style sphere line has 7 or 10 numbers" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5\n"
expect2 "a word in an atom line" "bad.data:11: an atom_style sphere line" "${H}Atoms\n\n1 1 0.2 1 0.5 x 0.5\n"
expect2 "an atom through the floor" "atom 1 reaches below the box floor zlo" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5 0.05\n2 1 0.2 1 0.5 0.5 0.5\n"
expect2 "a duplicate atom ID" "atom ID 1 appears twice" "${H}Atoms\n\n1 1 0.2 1 0.5 0.5 0.5\n1 1 0.2 1 0.5 0.5 0.5\n"
expect2 "no box" "lacks the box bounds" 't\n\n1 atoms\n\nAtoms\n\n1 1 0.2 1 0.5 0.5 0.5\n'
expect2 "a tilted box" "bad.data:6: a tilted (triclinic) box" 't\n\n1 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 0 0 xy xz yz\n'
expect2 "not a data file" "no 'N atoms' header line" 'hello\nworld\n'
expect2 "an empty file" "empty file" ''
out=$($P --from-lammps "$T/none.data" -o "$T/bad.h5" 2>&1); rc=$?
check "a missing file: exit 2 ($out)" '[ $rc -eq 2 ] && [[ "$out" == *"none.data: cannot open"* ]]'
out=$($P --from-lammps "$T/pile.data" --lammps-units real -o "$T/bad.h5" 2>&1); rc=$?
check "unknown units: exit 2 ($out)" '[ $rc -eq 2 ] && [[ "$out" == *"--lammps-units: unknown style '"'"'real'"'"'"* ]]'
out=$($P --lammps-units micro -o "$T/bad.h5" 2>&1); rc=$?
check "--lammps-units alone: exit 2 ($out)" '[ $rc -eq 2 ] && [[ "$out" == *"only with --from-lammps"* ]]'
out=$($P --from-lammps "$T/pile.data" --table "$T/t.txt" -o "$T/bad.h5" 2>&1); rc=$?
check "--table with --from-lammps: exit 2 ($out)" '[ $rc -eq 2 ] && [ ! -e "$T/bad.h5" ]'
exit $fail
