#!/usr/bin/env bash
# The paper's figures are readable at the size they are printed (issue 15:
# tick labels came out at 6-7 pt).  For every \fig{NAME}{FRACTION} in
# paper/paper.tex (and the \includegraphics of paper/*.tex), the gnuplot
# script that draws NAME.pdf, its PDF width (its own "pdfcairo ... size",
# that of a script it loads, or figures/style.gp's) and font size (style.gp's
# pdfcairo font) give the printed font size
#   font x FRACTION x \textwidth / PDF width,
# which must be at least 8 pt; the text width comes from the paper's
# geometry (a4paper, margin).  The fonts ",N" a script sets for labels must
# print at 7 pt or more.
set -u
n=0 fail=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
margin=$(grep -oE 'geometry\}|margin=[0-9.]+cm' paper/paper.tex | grep -oE '[0-9.]+' | head -1)
grep -q 'a4paper' paper/paper.tex || { bad "paper.tex is not a4paper: this check needs its page width"; exit 1; }
tw=$(awk -v m="$margin" 'BEGIN {printf "%.4f", (21.0 - 2 * m) / 2.54}')
base_font=$(grep -oE 'pdfcairo enhanced font "[^,]*,[0-9.]+"' figures/style.gp | grep -oE '[0-9.]+"$' | tr -d '"')
base_w=$(grep -oE 'pdfcairo .*size [0-9.]+in' figures/style.gp | grep -oE '[0-9.]+in$' | tr -d 'in')
ok "text width ${tw} in (a4, margin ${margin} cm); figures/style.gp: ${base_font} pt on ${base_w} in"
# script_of NAME: the script that draws NAME.pdf
script_of() {
  if [ -f "figures/$1.gp" ]; then echo "figures/$1.gp"; return; fi
  grep -hE "out='\\\$\(FIG\)/$1'" pipeline/*.mk | grep -oE 'figures/[a-z0-9-]+\.gp' | grep -v style.gp | head -1
}
# width_of SCRIPT: the PDF width in inches
width_of() {
  local w
  w=$(grep -E 'pdfcairo' "$1" | grep -oE 'size [0-9.]+in' | tail -1 | grep -oE '[0-9.]+')
  if [ -z "$w" ]; then
    for l in $(grep -oE 'load "?figures/[a-z0-9-]+\.gp' "$1" | grep -oE 'figures/[a-z0-9-]+\.gp' | grep -v style.gp); do
      w=$(grep -E 'pdfcairo' "$l" | grep -oE 'size [0-9.]+in' | tail -1 | grep -oE '[0-9.]+'); [ -n "$w" ] && break
    done
  fi
  echo "${w:-$base_w}"
}
figs=$(grep -ohE '\\fig\{[a-z0-9-]+\}\{[0-9.]+\}' paper/*.tex | sed -E 's/\\fig\{([^}]*)\}\{([^}]*)\}/\1 \2/')
figs+=$'\n'$(grep -ohE '\\includegraphics\[width=[0-9.]+\\(text|column)width\]\{[a-z0-9-]+\}' paper/*.tex |
  sed -E 's/.*width=([0-9.]+).*\{([^}]*)\}/\2 \1/')
nf=0
while read -r name frac; do
  [ -n "$name" ] || continue
  nf=$((nf + 1))
  sc=$(script_of "$name")
  if [ -z "$sc" ]; then bad "$name: no gnuplot script found for it"; continue; fi
  w=$(width_of "$sc")
  pt=$(awk -v f="$base_font" -v x="$frac" -v t="$tw" -v w="$w" 'BEGIN {printf "%.1f", f * x * t / w}')
  small=$(grep -oE 'font ",[0-9.]+"' "$sc" | grep -oE '[0-9.]+' | sort -n | head -1)
  spt=$(awk -v f="${small:-$base_font}" -v x="$frac" -v t="$tw" -v w="$w" 'BEGIN {printf "%.1f", f * x * t / w}')
  # a key beside the plot (outside right/left) in a figure printed at under
  # 0.7 of the text width squeezes the plot (issue 15: Fig. 13 at 40 %)
  if awk -v x="$frac" 'BEGIN {exit !(x < 0.7)}' && grep -qE '^set key .*outside (right|left)|^set key .*(right|left) outside' "$sc"; then
    bad "$name ($sc) at $frac of the text width has its key outside beside the plot"
  fi
  if awk -v p="$pt" -v s="$spt" 'BEGIN {exit !(p >= 8 && s >= 7)}'; then
    ok "$name ($sc, $w in at $frac of the text width): text ${pt} pt, smallest label ${spt} pt"
  else
    bad "$name ($sc, $w in at $frac of the text width): text ${pt} pt (min 8), smallest label ${spt} pt (min 7)"
  fi
done <<< "$figs"
[ "$nf" -gt 10 ] && ok "$nf figures checked" || bad "only $nf figures found in paper/*.tex"
exit $fail
