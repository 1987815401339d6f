# Paper Fig. 7: rim thickness and porosity before (open grey circles) and
# after (blue dots) each collision, one point per collision with status 0.
# Many collisions share a pile, and an impact changes the rim little, so the
# "after" dots are drawn first and the larger open "before" circles on top:
# both stay visible where they coincide.
# Table: tables/rim-points.dat (stats); thickness in m, drawn in um.
load "figures/style.gp"
f = tables."/rim-points.dat"
if (exists("synthetic") && synthetic) set label 99 "SYNTHETIC DATA (not simulated)" at graph 0.5,0.5 center rotate by 25 font ",26" tc rgb "#e0e0e0" back
um = 1e6
set logscale x
set xlabel "rim thickness (µm)"
set ylabel "rim porosity"
set key bottom left
plot f u ($5*um):6 w p lt 1 pt 7 ps 0.45 title "after", \
     f u ($3*um):4 w p lc rgb "#404040" pt 6 ps 1.3 lw 1.2 title "before"
