# The paper's Fig. 12: rim mass against collision number for each alpha,
# a) all collisions, b) the first 150.  Mean over realisations (line) and
# +- one standard deviation (band), the band's lower edge clipped at 0 ng:
# a rim mass is never negative, and a skewed spread (most realisations at
# zero, a few with a rim) would otherwise draw the band below the axis.  Table: data/RUN/tables/growth-mass.dat
# (collision, then one mean/sd column pair per alpha).
# Call: gnuplot -e "in='TABLE'; out='PATH_WITHOUT_EXT'; fmt='png|pdf'" figures/growth-collisions.gp
load 'figures/style.gp'
set datafile missing "nan"
stats in using 1 nooutput
ncol = STATS_columns
# one mean/sd pair per alpha after the collision column
nalpha = int((ncol - 1) / 2)
nmax = STATS_max
if (fmt eq "pdf") { set terminal pdfcairo enhanced font "Liberation Sans,9" size 6.4in,2.6in linewidth 1.2; set output out.".pdf" } \
else { set terminal pngcairo enhanced font "Liberation Sans,11" size 1500,620 linewidth 1.5; set output out.".png" }
lo(m, sd) = m - sd < 0 ? 0 : m - sd
set yrange [0:*]
set multiplot layout 1,2
set xlabel "collision number"
set ylabel "rim mass (ng)"
set key top left box opaque samplen 2 spacing 1.1 font ",9"
set title "a) all collisions"
set xrange [0:nmax]
plot for [i=1:nalpha] in using 1:(lo(column(2*i), column(2*i+1))):(column(2*i)+column(2*i+1)) \
       with filledcurves lt i fs transparent solid 0.2 noborder notitle, \
     for [i=1:nalpha] in using 1:(column(2*i)) with lines lt i lw 1.5 title "α = ".columnhead(2*i)
set title "b) first 150 collisions"
set xrange [0:150]
plot for [i=1:nalpha] in using 1:(lo(column(2*i), column(2*i+1))):(column(2*i)+column(2*i+1)) \
       with filledcurves lt i fs transparent solid 0.2 noborder notitle, \
     for [i=1:nalpha] in using 1:(column(2*i)) with lines lt i lw 1.5 title "α = ".columnhead(2*i)
unset multiplot
