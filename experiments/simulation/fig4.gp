# Fig. 4 of the paper: the error of Eq. 9 over time for each query, the two edge queries in red
# and green, the others in blue, log scale. Variables: fmt, out, lib, dir, nq (queries), bw, e1 and e2 (the edge
# queries, deg). The green edge curve is dashed and thinner: the two edge errors nearly coincide.
W = 900; H = 560
load lib . '/terminal.gp'
set title sprintf("Error of the generalized orientation against the exact one (Eq. 9), locally constant LWR, h = %s x spacing", bw)
set grid lc rgb '#dddddd'
set logscale y
set format y '10^{%T}'
set xlabel 't [s]'
set ylabel 'd(q, q_{exact}) [rad]'
set key bottom right box opaque
pos(x) = (x > 0 ? x : 1/0)
plot for [i = 1:nq - 2] dir . '/err.dat' index i using 2:(pos($3)) with lines lw 1 lc rgb blue title (i == 1 ? 'interior queries' : ''), \
     dir . '/err.dat' index 0 using 2:(pos($3)) with lines lw 3.5 lc rgb red title sprintf('edge query s = %s deg', e1), \
     dir . '/err.dat' index nq - 1 using 2:(pos($3)) with lines lw 1.5 dt (6,4) lc rgb green title sprintf('edge query s = %s deg', e2)
