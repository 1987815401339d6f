# Shared body of thickness-change-map.gp and porosity-change-map.gp (not a
# figure by itself): two heat maps of column `col` of the map tables with
# the zero contour.  The caller sets col and cblabel.
load "figures/style.gp"
if (fmt eq "pdf") { set terminal pdfcairo size 3.4in,4.6in } else { set terminal pngcairo size 900,1150 }
fp = tables."/map-ke-porosity.dat"
ft = tables."/map-ke-thickness.dat"
um = 1e6
# Zero contours, computed on the gridded means (empty cells are skipped).
set contour base
set cntrparam levels discrete 0
set cntrparam linear
unset surface
set table $c_por
splot fp u 1:2:col w l
unset table
set table $c_thk
splot ft u 1:2:(column(col)) w l
unset table
unset contour
set surface
# Diverging palette: red = decrease, white = 0, blue = increase, symmetric.
set palette defined (-1 "#b2182b", -0.5 "#ef8a62", 0 "#f7f7f7", 0.5 "#67a9cf", 1 "#2166ac")
stats fp u col nooutput
a1 = abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max)
stats ft u col nooutput
a2 = abs(STATS_min) > abs(STATS_max) ? abs(STATS_min) : abs(STATS_max)
amax = a1 > a2 ? a1 : a2
set cbrange [-amax:amax]
# The colour-bar title right of the tick labels (by default it sits over
# the longest ones, "-1"), with room for it.
set cblabel cblabel offset char 2.2,0
set rmargin at screen 0.84
if (exists("synthetic") && synthetic) set label 99 "SYNTHETIC DATA (not simulated)" at graph 0.5,0.5 center rotate by 20 font ",22" tc rgb "#a0404040" front
# Axes span the bin edges (columns 7-10 of the tables).
stats fp u (log10($7)):(log10($8)) nooutput
xlo = STATS_min_x; xhi = STATS_max_y
stats fp u 9:10 nooutput
plo = STATS_min_x; phi = STATS_max_y
stats ft u ($9*um):($10*um) nooutput
tlo = STATS_min_x; thi = STATS_max_y
set xrange [xlo:xhi]
# A panel whose map has no zero crossing has no contour: it gets no key
# (an empty key box otherwise) and a note instead.
undefine STATS_*
stats $c_por u 1 nooutput
n_por = exists("STATS_records") ? STATS_records : 0
undefine STATS_*
stats $c_thk u 1 nooutput
n_thk = exists("STATS_records") ? STATS_records : 0
set multiplot layout 2,1
set xlabel "log_{10} (kinetic energy KE / J)"
set key bottom left opaque
set ylabel "original porosity"
set label 1 "(a)" at graph 0.04,0.92 front
set yrange [plo:phi]
if (n_por > 0) {
    plot fp u 1:2:col w image notitle, \
         $c_por u 1:2 w l lt 4 lc rgb "black" dt 2 lw 2 title "zero change"
} else {
    set label 2 "no zero crossing" at graph 0.97,0.06 right front font ",9"
    unset key
    plot fp u 1:2:col w image notitle
    unset label 2
    set key bottom left opaque
}
set label 1 "(b)"
set yrange [tlo:thi]
set ylabel "original thickness (µm)"
if (n_thk > 0) {
    plot ft u 1:($2*um):col w image notitle, \
         $c_thk u 1:($2*um) w l lt 4 lc rgb "black" dt 2 lw 2 title "zero change"
} else {
    set label 2 "no zero crossing" at graph 0.97,0.06 right front font ",9"
    unset key
    plot ft u 1:($2*um):col w image notitle
    unset label 2
    set key bottom left opaque
}
unset multiplot
