#!/usr/bin/env bash
# The figures a referee sent back (issue 15), each checked on the script or
# on a run of it over a small constructed table:
#  - growth-rate: ten bin colours that differ (not ten near-identical blues),
#    a key that says what a bin is, the key not beside the plot;
#  - rim-pre-post: "before" drawn after (over) "after", as a different mark;
#  - change maps: no key (an empty box) when a map has no zero contour, the
#    colour-bar title moved off its tick labels;
#  - growth-collisions: the +-sd band never below 0 ng (gnuplot's own data
#    minimum after plotting a table whose mean - sd < 0);
#  - growth-mechanism: the top axis (the mean speeds) spans exactly the range
#    of the alpha axis, so each speed stands above its alpha; a table whose
#    low alphas have no loss (nan means) still draws.
set -u
T=$(mktemp -d /tmp/dustrim-figs.XXXXXX)
trap 'rm -rf "$T"' EXIT
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

# growth-rate: the colours of its ten curves, pairwise RGB distance
cols=$(grep -oE '#[0-9a-fA-F]{6}' <(sed -n '/^array col\[10\]/,/\]$/p' figures/growth-rate.gp))
ncol=$(printf '%s\n' "$cols" | grep -c '#')
rgb=$(for c in $cols; do printf '%d %d %d\n' "0x${c:1:2}" "0x${c:3:2}" "0x${c:5:2}"; done)
mind=$(printf '%s\n' "$rgb" | awk '{r[NR] = $1; g[NR] = $2; b[NR] = $3}
  END {m = 1e9; for (i = 1; i <= NR; i++) for (j = i + 1; j <= NR; j++) {d = sqrt((r[i]-r[j])^2 + (g[i]-g[j])^2 + (b[i]-b[j])^2); if (d < m) m = d}; printf "%d", (NR > 1 ? m : 0)}')
hues=$(printf '%s\n' "$rgb" | awk 'NF == 3 {r = $1 / 255; g = $2 / 255; b = $3 / 255
  mx = r; if (g > mx) mx = g; if (b > mx) mx = b; mn = r; if (g < mn) mn = g; if (b < mn) mn = b; d = mx - mn
  if (d == 0) h = 0; else if (mx == r) h = 60 * ((g - b) / d); else if (mx == g) h = 60 * ((b - r) / d + 2); else h = 60 * ((r - g) / d + 4)
  if (h < 0) h += 360; if (!c++ || h < lo) lo = h; if (h > hi) hi = h} END {printf "%d", hi - lo}')
npt=$(sed -n 's/^array ptype\[10\] = \[\(.*\)\]/\1/p' figures/growth-rate.gp | tr -d ' ' | tr ',' '\n' | sort -u | wc -l)
minw=$(printf '%s\n' "$rgb" | awk 'NF == 3 {d = sqrt((255-$1)^2 + (255-$2)^2 + (255-$3)^2); if (!c++ || d < m) m = d} END {printf "%d", m}')
check "growth-rate: ten bin colours ($ncol) spanning >= 90 degrees of hue ($hues; ten blues span ~10), pairwise RGB distance >= 20 ($mind), none near white (>= 90: $minw), ten point types ($npt)" \
  '[ "$ncol" = 10 ] && [ "$hues" -ge 90 ] && [ "$mind" -ge 20 ] && [ "$minw" -ge 90 ] && [ "$npt" = 10 ]'
check "growth-rate: the key says what a bin is (share of each run's collisions) and labels bins by percent" \
  'grep -q "title \"bin: share of each run" figures/growth-rate.gp && grep -q "%d–%d %%" figures/growth-rate.gp'
check "growth-rate and relative-velocity: key above the plot, not beside it" \
  '! grep -qE "^set key .*outside (right|left)" figures/growth-rate.gp figures/relative-velocity.gp'

# rim-pre-post: plot order and marks
order=$(grep -oE 'title "(before|after)"' figures/rim-pre-post.gp | tr -d '"' | awk '{print $2}' | tr '\n' ' ')
check "rim-pre-post: 'after' plotted first, 'before' on top ($order)" '[ "$order" = "after before " ]'
pb=$(grep 'title "before"' figures/rim-pre-post.gp | grep -oE 'pt [0-9]+'); pa=$(grep 'title "after"' figures/rim-pre-post.gp | grep -oE 'pt [0-9]+')
check "rim-pre-post: before and after as different marks ($pb / $pa)" '[ -n "$pb" ] && [ "$pb" != "$pa" ]'

# change maps: a table with no zero crossing (all cells positive) plots no key
mkdir -p "$T/tab"
for f in map-ke-porosity map-ke-thickness; do
  { echo "# constructed: every cell increases"
    for k in 1 2 3; do for p in 1 2; do
      echo "$((k - 16)).5 0.$((p + 5))5 4 $k.0 0.0$k 1e-$((16 - k)) 1e-$((17 - k)) 1e-$((16 - k)) 0.$((p + 5)) 0.$((p + 6))"; done; echo; done; } > "$T/tab/$f.dat"
done
out=$(gnuplot -e "tables='$T/tab'; out='$T/map'; fmt='png'" figures/thickness-change-map.gp \
  -e 'print sprintf("KEYLESS %d %d", n_por, n_thk)' 2>&1)
check "change map without a zero crossing: both panels drawn with no contour, so no key (${out##*KEYLESS })" \
  '[ -s "$T/map.png" ] && [[ "$out" == *"KEYLESS 0 0"* ]] && grep -q "if (n_por > 0)" figures/change-map.gp && grep -q "unset key" figures/change-map.gp'
check "change map: the colour-bar title is offset right of its tick labels" \
  'grep -qE "^set cblabel cblabel offset char [1-9]" figures/change-map.gp'

# growth-collisions: mean - sd < 0 in the table; what gnuplot plotted stays >= 0
{ echo "# collision a_mean a_sd b_mean b_sd"; echo "collision 1e-06 sd 1e-05 sd"
  for c in $(seq 0 20); do echo "$c 0.$((c % 7)) 0.9 $c.0 0.1"; done; } > "$T/mass.dat"
ymin=$(gnuplot -e "in='$T/mass.dat'; out='$T/gc'; fmt='png'" figures/growth-collisions.gp \
  -e 'print GPVAL_DATA_Y_MIN' 2>&1 | tail -1)
check "growth-collisions: table mean - sd down to -0.9 ng, band plotted from $ymin ng (>= 0)" \
  '[ -s "$T/gc.png" ] && awk -v y="$ymin" "BEGIN {exit !(y + 0 >= 0 && y != \"\")}"'
# growth-mechanism: a constructed table, its low alphas without losses (nan)
{ echo "# constructed"
  echo "alpha runs collisions speed_mean ke_median loss_share gain_mean loss_mean net_mean applied_mean clipped_share outside_share porosity_mean"
  echo "1e-6 2 100 0.004 1e-20 0 0.05 nan 0.05 0.05 0 1 0.56"
  echo "1e-4 2 100 0.12 1e-17 0 0.05 nan 0.05 0.05 0 1 0.57"
  echo "1e-2 2 100 3.9 1e-14 0.2 0.06 -0.05 0.04 0.04 0 1 0.62"
  echo "1e-1 2 100 22 1e-13 0.99 0.8 -0.05 -0.04 0 0.9 1 0.64"; } > "$T/tab/mech.dat"
rng=$(gnuplot -e "in='$T/tab/mech.dat'; out='$T/mech'; fmt='png'" figures/growth-mechanism.gp \
  -e 'print sprintf("%.12g %.12g %.12g %.12g", GPVAL_X_MIN, GPVAL_X_MAX, GPVAL_X2_MIN, GPVAL_X2_MAX)' 2>&1)
check "growth-mechanism: draws a table with nan losses; the speed axis spans the alpha axis ($rng)" \
  '[ -s "$T/mech.png" ] && awk -v r="$rng" "BEGIN {split(r, v, \" \"); exit !(v[1] > 0 && v[1] == v[3] && v[2] == v[4] && v[1] < 1e-6 && v[2] > 0.1)}"'
check "growth-mechanism: the top axis is labelled by the table's speeds" \
  'grep -q "x2tic(sprintf(\"%.2g\", \$4))" figures/growth-mechanism.gp'
exit $fail
