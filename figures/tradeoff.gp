# Speed against accuracy (issue 7): for every setting of the trade-off stage,
# the largest relative error of a campaign-level binned statistic against
# the campaign-weighted mean CPU time per collision, both relative to the
# reference.  Points on the Pareto front are ringed and joined.  The table
# (pipeline/8-tradeoff.mk): idx name cpu_s particle_steps speedup_cpu
# speedup_ps max_bin_error mean_abs_* (5) pareto failures goal_ratio, then
# err_ke0 .. the largest error in each KE stratum (issue 14; "-": the setting
# ran no case of that stratum), one small marker per stratum and setting.
load "figures/style.gp"
if (!exists("table")) table = "data/default/tables/tradeoff.dat"
set logscale x
set logscale y
set format y "10^{%T}"
set format x "%g"
set xlabel "particle-steps per collision / reference"
set ylabel "largest binned-statistic error / reference"
set key top right
# The goal of issue 7 (tradeoff.conf's stats.goal_error), from the table.
goal = real(system("awk '/^# goal_error/ {print $3}' ".table))
# Errors of 0 (the reference itself) are drawn at the floor of the axis.
efloor = 1e-5
err(e) = (e > efloor ? e : efloor)
set yrange [efloor * 0.5:*]
set xrange [*:1.5]
# Settings with a run stopped by a safety check (failures > 0) have no error
# and are left out.  Only the Pareto front, the default and the reference are
# named (the settings that share the default's freezing sit on top of it).
ok(e, f) = (f == 0 ? err(e) : NaN)
sok(e) = (e == e ? err(e) : NaN)  # a failed stratum (nan) is left out, not drawn at the floor
set datafile missing "-"
nstrata = int(system("awk '/^# strata/ {print $3; exit}' ".table))
scol = int(system("awk '/^# strata/ {print $5; exit}' ".table))
slabel(k) = system(sprintf("awk '/^# stratum %d / {printf \"%%.0e..%%.0e J\", $4, $5}' %s", k, table))
plot for [k=0:nstrata-1] table using (1/$6):(sok(column(scol + k))) with points pt (k % 5) + 1 ps 0.6 \
         title "stratum ".slabel(k), \
     table using (1/$6):(ok($7, $14)) with points lt 4 pt 7 ps 1.0 title "setting", \
     "< awk '$1 !~ /^#/ && $13 == 1' ".table." | sort -g -k6" \
         using (1/$6):(err($7)) with linespoints lt 2 pt 6 ps 2.0 title "Pareto front", \
     "< awk '$1 !~ /^#/ && ($13 == 1 || $2 == \"default\" || $2 == \"reference\")' ".table \
         using (1/$6):(ok($7, $14)):2 with labels offset char 0.8,0.6 left font ",8" notitle, \
     goal with lines lt 3 dt 2 title sprintf("%g %% goal", 100 * goal)
