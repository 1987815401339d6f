# Relative speed of a bare chondrule and dust of radius r under the two
# turbulence formulas: the paper's V_g Re^1/4 (St_1 - St_2) (solid) and the
# general expression of Ormel & Cuzzi 2007 (dashed), one colour per alpha.
# Table: data/RUN/tables/growth-velocity.dat (r in um, then paper/oc07
# column pairs per alpha, cm/s).
# The key sits above the plot in rows: beside it (outside right) it took
# 60 % of the PDF's width and squeezed the plot to 40 %.
# Call: gnuplot -e "in='TABLE'; out='PATH_WITHOUT_EXT'; fmt='png|pdf'" figures/relative-velocity.gp
load 'figures/style.gp'
if (fmt eq "pdf") { set terminal pdfcairo size 3.4in,3.2in } else { set terminal pngcairo size 900,840 }
stats in using 1 nooutput
nalpha = int((STATS_columns - 1) / 2)
set logscale xy
set format y "10^{%L}"
set xlabel "dust radius r (µm)"
set ylabel "relative speed Δv (cm/s)"
set key outside top center horizontal maxrows 3 box opaque samplen 3 spacing 1.0 width -2
set xrange [*:*] noextend
plot for [i=1:nalpha] in using 1:(column(2*i)) with lines lt i lw 1.5 dt 1 \
       title "α = ".substr(columnhead(2*i), 7, 20), \
     for [i=1:nalpha] in using 1:(column(2*i+1)) with lines lt i lw 1.5 dt 2 notitle, \
     NaN with lines lc rgb "black" dt 1 title "paper", \
     NaN with lines lc rgb "black" dt 2 title "Ormel and Cuzzi 2007"
