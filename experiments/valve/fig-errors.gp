# Valve turning: errors per query against the noise-free truth, for locally constant (the paper),
# locally linear and naive regression and the nearest demo. Top: at the start (t = 0); bottom:
# the max over the movement at equal phase. Variables: fmt, out, lib, dir.
W = 1100; H = 760
load lib . '/terminal.gp'
set multiplot layout 2,2 title "Valve turning: errors against the exact movement, per new start angle"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set grid ytics lc rgb '#dddddd'
set xlabel 'query: start angle s [deg]'
set key top right box opaque font ',8'
orange = '#f09020'; gray = '#808080'; brown = '#8a5a2b'
set logscale y; set format y '10^{%T}'; set yrange [1e-4:3]
set ylabel 'orientation error at t = 0 [rad]'
plot dir . '/errors.dat' using 3:xtic(2) lc rgb blue title 'locally constant (paper)', '' using 4 lc rgb orange title 'locally linear', \
     '' using 5 lc rgb gray title 'naive', '' using 6 lc rgb brown title 'nearest demo'
unset key
set yrange [0.1:100]; set format y '%g'
set ylabel 'position error at t = 0 [mm]'
plot dir . '/errors.dat' using 7:xtic(2) lc rgb blue notitle, '' using 8 lc rgb orange notitle, \
     '' using 9 lc rgb gray notitle, '' using 10 lc rgb brown notitle
set yrange [1e-3:3]; set format y '10^{%T}'
set ylabel 'max orientation error [rad]'
plot dir . '/errors.dat' using 11:xtic(2) lc rgb blue notitle, '' using 12 lc rgb orange notitle, \
     '' using 13 lc rgb gray notitle, '' using 14 lc rgb brown notitle
set yrange [0.1:100]; set format y '%g'
set ylabel 'max position error [mm]'
plot dir . '/errors.dat' using 15:xtic(2) lc rgb blue notitle, '' using 16 lc rgb orange notitle, \
     '' using 17 lc rgb gray notitle, '' using 18 lc rgb brown notitle
unset multiplot
