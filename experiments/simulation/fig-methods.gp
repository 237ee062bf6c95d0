# The figure the paper lacks: the max error per query for locally constant (the paper), locally
# linear and naive (quaternion components regressed, then normalized) regression.
# Variables: fmt, out, lib, dir, bw.
W = 900; H = 520
load lib . '/terminal.gp'
set title sprintf("Max orientation error per query (Eq. 9), h = %s x spacing", bw)
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set logscale y
set format y '10^{%T}'
set yrange [1e-5:1]
set grid ytics lc rgb '#dddddd'
set xlabel 'query: goal angle s [deg]'
set ylabel 'max_t d(q, q_{exact}) [rad]'
set key top center box opaque horizontal
plot dir . '/methods.dat' using 3:xtic(2) lc rgb blue title 'locally constant (paper)', \
     '' using 4 lc rgb '#f09020' title 'locally linear', \
     '' using 5 lc rgb '#808080' title 'naive (components, normalized)'
