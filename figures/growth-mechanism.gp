# What drives growth and erosion against alpha (docs/growth.md, "What drives
# growth and erosion"): what the forest made of each alpha's impacts over all
# realisations of the growth runs.
#  (a) the share of collisions the classifier called a loss, and the share
#      whose loss was larger than the rim and was clipped at zero; the top
#      axis gives the mean impact speed at each alpha (the speed, not the
#      partner's size, moves with alpha);
#  (b) the mean predicted mass change of a gain collision, of a loss
#      collision, and over all collisions (ng, before the clip).
# Table: data/RUN/tables/growth-mechanism.dat (grow_mechanism in
# src/grow/grow.c: alpha runs collisions speed_mean ke_median loss_share
# gain_mean loss_mean net_mean applied_mean clipped_share outside_share
# porosity_mean).
# Call: gnuplot -e "in='TABLE'; out='PATH_WITHOUT_EXT'; fmt='png|pdf'" figures/growth-mechanism.gp
load 'figures/style.gp'
if (fmt eq "pdf") { set terminal pdfcairo size 3.4in,4.4in } else { set terminal pngcairo size 900,1160 }
set datafile missing "nan"
set multiplot layout 2,1 margins 0.17, 0.95, 0.09, 0.90 spacing 0, 0.09
# both x axes logarithmic over the table's alphas and half a decade beyond
stats in using 1 nooutput
lo = STATS_min / sqrt(10.0); hi = STATS_max * sqrt(10.0)
set logscale x
set logscale x2
set format x "10^{%L}"
set xrange [lo:hi]
set x2range [lo:hi]
set offsets 0, 0, graph 0.05, graph 0.05
# (a) the loss share, with the mean speed on the top axis
set x2tics out nomirror
set x2label "mean impact speed (m s^{-1})"
set xlabel ""
set ylabel "share of collisions (%)"
set yrange [-5:105]
set key top left
set label 1 "(a)" at graph 0.93, graph 0.12 font ",11"
plot in using 1:(100*$6):x2tic(sprintf("%.2g", $4)) axes x2y1 with points ps 0 notitle, \
     in using 1:(100*$6) with linespoints lt 2 lw 1.6 pt 5 title "called a loss", \
     in using 1:(100*$11) with linespoints lt 4 lw 1.2 pt 13 dt 2 title "loss clipped (bare rim)"
# (b) the predicted mass change per collision
unset x2tics
unset x2label
set xtics mirror
set xlabel "turbulence strength α"
set ylabel "mean predicted Δm (ng)"
set yrange [*:*]
set key top left
set label 1 "(b)" at graph 0.93, graph 0.12 font ",11"
plot 0 with lines lc rgb "#7f7f7f" dt 2 notitle, \
     in using 1:7 with linespoints lt 3 lw 1.6 pt 9 title "per gain", \
     in using 1:8 with linespoints lt 2 lw 1.6 pt 5 title "per loss", \
     in using 1:9 with linespoints lt 1 lw 1.6 pt 7 title "per collision"
unset multiplot
