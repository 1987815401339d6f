# The paper's Fig. 13: the mean rim mass change per collision against alpha.
# Each realisation's collision sequence is cut into ten equal bins by
# collision number (bin 1: its first tenth of the collisions, bin 10: its
# last tenth); one curve per bin, coloured from early (light green) to late
# (dark purple) along viridis (0.85 to 0: no yellow on white), whose ten
# steps stay apart in hue and lightness, each with its own point type.
# The key, above the plot, names the bins by their share of the sequence,
# so the plot keeps the whole width.  Table:
# data/RUN/tables/growth-rate.dat (alpha, then mean/sd pairs for bins 1-10).
# Call: gnuplot -e "in='TABLE'; out='PATH_WITHOUT_EXT'; fmt='png|pdf'" figures/growth-rate.gp
load 'figures/style.gp'
if (fmt eq "pdf") { set terminal pdfcairo size 3.4in,3.3in } else { set terminal pngcairo size 900,860 }
set datafile missing "nan"
set logscale x
set format x "10^{%L}"
set xlabel "turbulence strength α"
set ylabel "mean growth rate (ng per collision)"
set key outside top center horizontal maxcols 4 box opaque samplen 1.2 spacing 1.0 width -2 \
    title "bin: share of each run's collisions"
# viridis at ten points from 0.85 to 0: early bins light, late dark
array col[10] = ["#bddf26", "#7ad151", "#44bf70", "#22a884", "#21918c", "#2a788e", \
                 "#355f8d", "#414487", "#482475", "#440154"]
array ptype[10] = [5, 7, 9, 11, 13, 4, 6, 8, 10, 12]
set xrange [*:*] noextend
set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05
plot 0 with lines lc rgb "#7f7f7f" dt 2 notitle, \
     for [b=1:10] in using 1:(column(2*b)) with linespoints lc rgb col[b] pt ptype[b] ps (fmt eq "pdf" ? 0.5 : 0.8) lw 1.4 \
       title sprintf("%d: %d–%d %%", b, 10*(b-1), 10*b)
