# Fig. 2 of the paper: the four quaternion components over time, the database in blue, the
# generalized trajectories in red. Variables: fmt, out, dir (plot data), bw (bandwidth factor).
W = 1000; H = 720
load lib . '/terminal.gp'
set multiplot layout 2,2 title sprintf("Minimum-jerk SLERP database (blue) and LWR generalization to the midpoint queries (red), h = %s x spacing", bw)
set grid lc rgb '#dddddd'
set xlabel 't [s]'
set key bottom left box opaque
names = "q_w q_x q_y q_z"
do for [c = 1:4] {
  set ylabel word(names, c) . ' [1]'
  plot dir . '/db-q.dat' using 2:(column(c + 2)) with lines lw 1 lc rgb blue title (c == 1 ? 'database (demos)' : ''), \
       dir . '/gen-q.dat' using 2:(column(c + 2)) with lines lw 2 dt (8,4) lc rgb red title (c == 1 ? 'generalized (queries)' : '')
  unset key
}
unset multiplot
