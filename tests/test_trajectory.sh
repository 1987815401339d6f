#!/usr/bin/env bash
# Trajectories for OVITO and ParaView (issue 15): dustrim-collide --frames N
# keeps N frames evenly over run.t_end; dustrim-export --set export.series=seq_
# writes them as an XDMF temporal collection over one HDF5 file and a
# multi-frame LAMMPS dump with ITEM: TIME, per-grain fate and contact count.
# Both are parsed here; the contact counts are recomputed by brute force; meshio
# reads the XDMF where /usr/bin/python3 has it; the render stage's animation
# of the sequence has no two identical PNGs.
set -u
B=build/bin
T=$(mktemp -d /tmp/dustrim-traj.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

$B/dustrim-benchscene --set n=120 --set pile_radius=10e-6 --set rmax=2e-6 \
  -o "$T/piles.h5" --projectiles-out "$T/proj.h5" > /dev/null
args=(--piles "$T/piles.h5" --pile 0 --projectiles "$T/proj.h5" --projectile 1 --speed 5 --angle 20
      --seed 3 --config pipeline/config/smoke/collide.conf --set t_end=4e-8)
$B/dustrim-collide "${args[@]}" --frames 5 -o "$T/c.h5"
check "dustrim-collide --frames 5 runs" '[ $? -eq 0 ] && [ -f "$T/c.h5" ]'
list=$($B/dustrim-export --list "$T/c.h5")
seq=$(printf '%s\n' "$list" | grep -c '^seq_')
check "five sequence frames seq_0000..seq_0004 besides first_contact, mid, end ($seq)" \
  '[ "$seq" = 5 ] && printf "%s\n" "$list" | grep -q "^seq_0004 " && printf "%s\n" "$list" | grep -q "^mid "'
times=$(printf '%s\n' "$list" | awk '/^seq_/ {print $2}' | tr '\n' ' ')
check "evenly over [0, t_end = 4e-8 s] within dt/2 ($times)" \
  'printf "%s\n" "$list" | awk "/^seq_/ {k = substr(\$1, 5) + 0; w = 1e-8 * k; d = \$2 - w; if (d < 0) d = -d; if (d > 1e-10) bad = 1} END {exit bad}"'
$B/dustrim-collide "${args[@]}" --frames -o "$T/c0.h5"
check "--frames alone: the named frames only (no seq_)" '! $B/dustrim-export --list "$T/c0.h5" | grep -q "^seq_"'
check "keeping frames does not change the run: same final positions" \
  '[ "$(h5dump -d /final/position "$T/c.h5" | tail -n +3)" = "$(h5dump -d /final/position "$T/c0.h5" | tail -n +3)" ]'
out=$($B/dustrim-collide "${args[@]}" --frames 1001 -o "$T/x.h5" 2>&1); rc=$?
check "--frames 1001: exit 2 ($out)" '[ $rc -eq 2 ] && [[ "$out" == *"--frames: '"'"'1001'"'"' is not an integer in [0, 1000]"* ]] && [ ! -e "$T/x.h5" ]'

msg=$($B/dustrim-export --set export.series=seq_ -o "$T/s" "$T/c.h5" 2>&1)
check "export.series=seq_ writes s.h5, s.xdmf, s.dump ($msg)" '[ $? -eq 0 ] && [ -s "$T/s.h5" ] && [ -s "$T/s.xdmf" ] && [ -s "$T/s.dump" ]'
ng=$(h5dump -a /n_grains "$T/c.h5" | awk '/\(0\)/ {print $2}')
rch=$(h5dump -m %.17g -a /chondrule_radius "$T/c.h5" | awk '/\(0\)/ {print $2}')

# The dump: five frames, each ITEM: TIME then ITEM: TIMESTEP k, N atoms.
hdr=$(awk '/^ITEM: TIME$/ {getline t; getline; getline s; getline; getline a; print t, s, a}' "$T/s.dump")
check "dump: 5 frames, each ITEM: TIME, TIMESTEP 0..4, $ng atoms" \
  '[ "$(printf "%s\n" "$hdr" | wc -l)" = 5 ] && printf "%s\n" "$hdr" | awk -v n="$ng" "{if (\$2 != NR - 1 || \$3 != n) bad = 1} END {exit bad}"'
dtimes=$(printf '%s\n' "$hdr" | awk '{print $1}' | tr '\n' ' ')
check "dump: the frame times are the collision's, increasing ($dtimes)" \
  '[ "$(printf "%s\n" "$hdr" | awk "{printf \"%.6e \", \$1}")" = "$(printf "%s\n" "$list" | awk "/^seq_/ {printf \"%.6e \", \$2}")" ]'
check "dump: columns id type x y z radius vx vy vz fate contacts" \
  '[ "$(grep -c "^ITEM: ATOMS id type x y z radius vx vy vz fate contacts$" "$T/s.dump")" = 5 ]'
check "dump: fates are 0, 1 or 2; pile grains undisturbed in frame 0" \
  'awk "/^ITEM: TIME\$/ {f++} /^ITEM: ATOMS/ {a = 1; next} /^ITEM/ {a = 0} a && (\$10 < 0 || \$10 > 2) {bad = 1} a && f == 1 && \$2 == 1 && \$10 != 0 {bad = 1} END {exit bad}" "$T/s.dump"'
# Contact counts of the last frame by brute force (outcome.contact_tol at its default 0.01; the surface counts one).
awk -v R="$rch" '/^ITEM: TIME$/ {f++; m = 0} /^ITEM: ATOMS/ {a = 1; next} /^ITEM/ {a = 0}
  a && f == 5 {m++; x[m] = $3; y[m] = $4; z[m] = $5; r[m] = $6; c[m] = $11}
  END {tol = 1.01; for (i = 1; i <= m; i++) {k = 0
         h = sqrt(x[i] ^ 2 + y[i] ^ 2 + (z[i] + R) ^ 2) - R; if (h <= r[i] * tol) k++
         for (j = 1; j <= m; j++) if (j != i) {d2 = (x[i] - x[j]) ^ 2 + (y[i] - y[j]) ^ 2 + (z[i] - z[j]) ^ 2
           if (d2 < ((r[i] + r[j]) * tol) ^ 2) k++}
         if (k != c[i]) bad++; tot += k}
       print bad + 0, tot}' "$T/s.dump" > "$T/brute"
read -r nbad ntot < "$T/brute"
check "dump: every contact count equals the brute-force count ($nbad differ; $ntot contacts in all)" \
  '[ "$nbad" = 0 ] && [ "$ntot" -gt "$ng" ]'

# The XDMF: a temporal collection of 5 Polyvertex grids whose datasets exist
# in s.h5 (read with awk: python3 is not part of a bare Debian).
awk 'BEGIN {RS = "<"} /^Xdmf / {match($0, /Version="[^"]*"/); v = substr($0, RSTART + 9, RLENGTH - 10)}
  /^Grid / && /GridType="Collection"/ {match($0, /CollectionType="[^"]*"/); ct = substr($0, RSTART + 16, RLENGTH - 17)}
  /^Grid / && /GridType="Uniform"/ {ng++}
  /^Time / {match($0, /Value="[^"]*"/); t = t sprintf("%.6e ", substr($0, RSTART + 7, RLENGTH - 8))}
  /^Topology / {match($0, /TopologyType="[^"]*"/); topo[substr($0, RSTART + 14, RLENGTH - 15)] = 1}
  /^Attribute / {match($0, /Name="[^"]*"/); att[substr($0, RSTART + 6, RLENGTH - 7)] = 1}
  /^DataItem / {sub(/^[^>]*>/, ""); gsub(/[ \n]/, ""); ref[++nr] = $0}
  END {printf "%s Collection %s %d\n%s\n", v, ct, ng, substr(t, 1, length(t) - 1)
       for (k in topo) tp = tp (tp ? " " : "") k; print tp
       n = 0; for (k in att) names[++n] = k
       for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (names[j] < names[i]) {x = names[i]; names[i] = names[j]; names[j] = x}
       for (i = 1; i <= n; i++) an = an (i > 1 ? " " : "") names[i]; print an
       for (i = 1; i <= nr; i++) print "REF", ref[i]}' "$T/s.xdmf" > "$T/xdmf.txt"
read -r l1 < "$T/xdmf.txt"
check "xdmf: version 3, a Temporal Collection of 5 grids ($l1)" '[ "$l1" = "3.0 Collection Temporal 5" ]'
check "xdmf: the grids' times are the dump's" '[ "$(sed -n 2p "$T/xdmf.txt") " = "$(printf "%s\n" "$hdr" | awk "{printf \"%.6e \", \$1}")" ]'
check "xdmf: Polyvertex grids with fate and contacts attributes" \
  '[ "$(sed -n 3p "$T/xdmf.txt")" = Polyvertex ] && sed -n 4p "$T/xdmf.txt" | grep -q "contacts fate id origin radius velocity"'
names=$(h5dump -n "$T/s.h5")
miss=$(grep '^REF' "$T/xdmf.txt" | sed 's/^REF s.h5://' | while read -r p; do [[ "$names" == *" $p"* ]] || echo "$p"; done | wc -l)
check "xdmf: all $(grep -c '^REF' "$T/xdmf.txt") dataset references are in s.h5 by relative name ($miss missing)" \
  '[ "$miss" = 0 ] && ! grep "^REF" "$T/xdmf.txt" | grep -qv "^REF s.h5:/"'
check "s.h5: schema dustrim-trajectory, 5 frames, frame 3 named seq_0003" \
  'h5dump -a /schema "$T/s.h5" | grep -q dustrim-trajectory && [ "$(h5dump -a /frames "$T/s.h5" | awk "/\(0\)/ {print \$2}")" = 5 ] && h5dump -a /frames/0003/name "$T/s.h5" | grep -q seq_0003'
check "export records the collision's seed (3), read as the text it is stored as" \
  '[ "$(h5dump -a /seed "$T/s.h5" | awk -F\" "/\(0\)/ {print \$2}")" = 3 ]'

if /usr/bin/python3 -c 'import meshio, h5py, numpy' 2> /dev/null; then
  res=$(/usr/bin/python3 - "$T" 2>&1 <<'PY'
import sys, warnings, numpy as np, h5py, meshio
warnings.simplefilter("ignore")
d = sys.argv[1]
with meshio.xdmf.TimeSeriesReader(d + "/s.xdmf") as r:
    pts, cells = r.read_points_cells()
    out = [str(r.num_steps), str(len(pts)), cells[0].type]
    with h5py.File(d + "/s.h5", "r") as f:
        same = all(np.array_equal(r.read_data(k)[1]["contacts"], f["frames/%04d/contacts" % k][()])
                   for k in range(r.num_steps))
    out.append(str(same))
print(" ".join(out))
PY
)
  check "meshio's TimeSeriesReader: 5 steps of $ng vertices, contacts as in s.h5 ($res)" '[ "$res" = "5 $ng vertex True" ]'
  $B/dustrim-export --set export.frame=end -o "$T/one" "$T/c.h5" 2> /dev/null
  res=$(/usr/bin/python3 -c 'import sys, warnings; warnings.simplefilter("ignore"); import meshio; m = meshio.read(sys.argv[1]); print(len(m.points), sorted(m.point_data))' "$T/one.xdmf" 2>&1)
  check "meshio.read opens the one-frame export ($res)" '[[ "$res" == "$ng ["*"contacts"*"fate"* ]]'
else
  ok "# SKIP meshio is not installed for /usr/bin/python3 (Debian: python3-meshio)"
fi

out=$($B/dustrim-export --set export.series=nope -o "$T/bad" "$T/c.h5" 2>&1); rc=$?
check "export.series with no such frames: exit 2, one line ($out)" \
  '[ $rc -eq 2 ] && [[ "$out" == *"export.series: no frame of"*"starts with '"'"'nope'"'"'"* ]] && [ ! -e "$T/bad.h5" ] && [ ! -e "$T/bad.dump" ] && [ ! -e "$T/bad.xdmf" ]'

# The animation of the sequence: 5 PNGs, no two identical (the time bar
# tells apart even frames of a scene at rest).
mkdir -p "$T/anim"
$B/dustrim-render --sequence --config pipeline/config/smoke/render.conf --set width=96 --set height=96 \
  --set half_width=20e-6 -o "$T/anim" "$T/c.h5" 2> /dev/null
np=$(ls "$T/anim"/frame-*.png 2> /dev/null | wc -l)
nu=$(md5sum "$T/anim"/frame-*.png 2> /dev/null | awk '{print $1}' | sort -u | wc -l)
check "animation: 5 frames from the seq_ frames, 5 distinct PNGs ($np frames, $nu distinct)" '[ "$np" = 5 ] && [ "$nu" = 5 ]'
# a run stopped early as quiet (quiet_ke = 1: calm once below the impact KE, a 2 ns window):
# the frames after the stop repeat its state, and still give distinct PNGs
$B/dustrim-collide "${args[@]}" --set quiet_ke=1 --set quiet_window=2e-9 --frames 5 -o "$T/rest.h5" 2> /dev/null
qs=$(h5dump -a /quiet_stop "$T/rest.h5" | awk '/\(0\)/ {print $2}')
check "the quiet run stopped early (quiet_stop $qs), the last frames repeat its final state" \
  '[ "$qs" = 1 ] && [ "$(h5dump -d /frames/seq_0003/position "$T/rest.h5" | tail -n +3)" = "$(h5dump -d /frames/seq_0004/position "$T/rest.h5" | tail -n +3)" ]'
check "those frames keep their own times" \
  '$B/dustrim-export --list "$T/rest.h5" | awk "/^seq_0004/ {exit !(\$2 == 4e-08)}"'
mkdir -p "$T/rest"
$B/dustrim-render --sequence --config pipeline/config/smoke/render.conf --set width=96 --set height=96 \
  --set half_width=20e-6 -o "$T/rest" "$T/rest.h5" 2> /dev/null
nu=$(md5sum "$T/rest"/frame-*.png 2> /dev/null | awk '{print $1}' | sort -u | wc -l)
check "a scene that does not move: still 5 distinct frames, by the time bar ($nu)" '[ "$nu" = 5 ]'
$B/dustrim-render --sequence --config pipeline/config/smoke/render.conf --set width=96 --set height=96 \
  --set half_width=20e-6 --set time_bar=0 -o "$T/rest" "$T/rest.h5" 2> /dev/null
nu=$(md5sum "$T/rest"/frame-000[234].png 2> /dev/null | awk '{print $1}' | sort -u | wc -l)
check "without the bar (time_bar = 0) the three frames after the stop are identical: the bar tells them apart ($nu)" '[ "$nu" = 1 ]'
exit $fail
