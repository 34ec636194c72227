# Speed against error, one panel per scene, from docs/accuracy.csv (written by
# `scanvdb_bench accuracy`). Usage: gnuplot -e "csv='docs/accuracy.csv'; png='docs/accuracy.png'" bench/accuracy_plot.gp
# x: microseconds per ray (intersection, one thread); y: mean hit distance to the true surface
# in voxels; log-log. Grey: every setting; line: the Pareto front; square: the default; star: the
# peer (vdb_tool -iso2ls + vdb_render).
if (!exists("csv")) csv = 'docs/accuracy.csv'
if (!exists("png")) png = 'docs/accuracy.png'
set datafile separator ','
set terminal pngcairo size 1500,1050 font ',9'
set output png
set logscale xy
set format y '%.0e'
set grid
scenes = "sphere torus marschner-lobb thin-shell aniso noisy head"
set multiplot layout 3,3 title 'Speed against error (x: us/ray, y: mean hit distance, voxels)'
do for [i = 1:words(scenes)] {
    s = word(scenes, i)
    set title s
    plot csv using ((strcol(1) eq s && strcol(2) eq 'run') ? $8 : NaN):($11 > 0 ? $11 : NaN) \
             with points pt 7 ps 0.4 lc rgb '#999999' title 'settings', \
         csv using ((strcol(1) eq s && strcol(2) eq 'run' && $21 == 1) ? $8 : NaN):($11 > 0 ? $11 : NaN) \
             with linespoints pt 7 ps 0.6 lw 2 lc rgb '#1f77b4' title 'Pareto front', \
         csv using ((strcol(1) eq s && $22 == 1) ? $8 : NaN):11 \
             with points pt 5 ps 1.4 lc rgb '#d62728' title 'default', \
         csv using ((strcol(1) eq s && strcol(2) eq 'peer') ? $8 : NaN):11 \
             with points pt 3 ps 2 lw 2 lc rgb '#2ca02c' title 'peer'
}
unset multiplot
