# Fig. 2 of the paper: the end state of the collision of Fig. 1 with the
# grains coloured by their fate (a) lost (red), displaced (yellow),
# undisturbed (green), and (b) the same with the displaced grains removed.
# Composes dir/fate-a.png and dir/fate-b.png from dustrim-render; colours,
# counts, pixel size and scale bar come from dir/panels.gp.
#   gnuplot -e "dir='data/RUN/render'; out='figures/RUN/snapshot-fates'; fmt='pdf'" figures/fates.gp
load "figures/style.gp"
load dir."/panels.gp"
if (fmt eq "pdf") {
    set terminal pdfcairo enhanced font "Liberation Sans,9" size 6.4in,3.4in linewidth 1.2
} else {
    set terminal pngcairo enhanced font "Liberation Sans,13" size 1500,800 linewidth 1.5
}
set output out.".".fmt
unset border; unset tics; unset grid; unset key
set size ratio -1
set xrange [0:panel_w]; set yrange [0:panel_h]
bar_px = bar_um / um_per_px
ink = (fate_view eq "top") ? "#ffffff" : "#000000"
set multiplot layout 1,2 margins 0.01,0.99,0.01,0.84 spacing 0.01,0.0
do for [k = 1:2] {
    letter = "ab"[k:k]
    set title (k == 1 ? "lost, displaced and undisturbed grains" : "displaced grains removed") offset 0,-0.3
    set label 1 "(".letter.")" at graph 0.03, graph 0.94 front font ",14" tc rgb ink
    # scale bar: below the letter in the side view's white sky, lower left on a top view
    bx = 0.06 * panel_w
    by = (fate_view eq "top") ? 0.06 : 0.84
    set arrow 1 from first bx, graph by to first (bx + bar_px), graph by nohead front lw 4 lc rgb ink
    set label 2 sprintf("%g {/Symbol m}m", bar_um) at first (bx + bar_px / 2), graph (by + 0.04) center front tc rgb ink
    # legend: one row of coloured discs with the pile-grain counts above both panels
    if (k == 1) {
        set label 3 sprintf("lost (%d)", n_lost) at screen 0.20, screen 0.965 front point pt 7 ps 1.6 lc rgb colour_lost offset 1,0
        set label 4 sprintf("displaced (%d)", n_displaced) at screen 0.38, screen 0.965 front point pt 7 ps 1.6 lc rgb colour_displaced offset 1,0
        set label 5 sprintf("undisturbed (%d)", n_undisturbed) at screen 0.56, screen 0.965 front point pt 7 ps 1.6 lc rgb colour_undisturbed offset 1,0
        if (fate_projectile eq "purple") {
            set label 6 "projectile" at screen 0.76, screen 0.965 front point pt 7 ps 1.6 lc rgb colour_projectile offset 1,0
        }
    } else {
        unset label 3; unset label 4; unset label 5; unset label 6
    }
    plot dir."/fate-".letter.".png" binary filetype=png with rgbimage notitle
}
unset multiplot
