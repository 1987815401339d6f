# The learning curve (issue 13): a) the classifier's test accuracy against
# the number of (class-balanced) training collisions, mean and sd over the
# random subsets, with the fit acc(n) = a - b / sqrt(n) and the paper's 88 %;
# b) the test MAE of the gain and loss mass regressors against the training
# rows drawn.  Table: data/RUN/tables/forest-learning.dat (dustrim-forest
# --learning; its second header line holds the fit's a and b).
# Call: gnuplot -e "in='TABLE'; out='PATH_WITHOUT_EXT'; fmt='png|pdf'" figures/learning-curve.gp
load 'figures/style.gp'
set datafile missing "nan"
# Two panels side by side: twice the width of the shared style.
if (fmt eq "pdf") {
    set terminal pdfcairo enhanced font "Liberation Sans,9" size 6.8in,2.6in linewidth 1.2
    set output out.".pdf"
} else {
    set terminal pngcairo enhanced font "Liberation Sans,11" size 1500,620 linewidth 1.5
    set output out.".png"
}
# The fit's coefficients, words 13 and 14 of the table's second line.
fitline = system(sprintf("sed -n 2p '%s'", in))
a = real(word(fitline, 13))
b = real(word(fitline, 14))
set multiplot layout 1,2
set logscale x
set xlabel "training collisions (classifier, after balancing)"
set ylabel "test accuracy"
set yrange [0:1.05]
set key bottom right
set title "a) gain / loss classifier" font ",11"
plot in skip 4 using 3:4:5 with yerrorlines lt 1 pt 7 title "mean ± sd over subsets", \
     (x > 0 ? a - b / sqrt(x) : 1/0) with lines lt 2 dt 2 title sprintf("a - b/√n, a = %.2f", a), \
     0.88 with lines lc rgb "#7f7f7f" dt 3 title "paper: 88 %"
set ylabel "test MAE (ng)"
set yrange [*:*]
set logscale y
set xlabel "training collisions drawn"
set key top right
set title "b) mass-change regressors" font ",11"
plot in skip 4 using 2:($6*1e12):($7*1e12) with yerrorlines lt 1 pt 7 title "gain", \
     in skip 4 using 2:($8*1e12):($9*1e12) with yerrorlines lt 3 pt 5 title "loss"
unset multiplot
