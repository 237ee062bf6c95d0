# Fig. 3 of the paper: the rotation-difference vectors r = log(q_i * conj(q_k)) (Eq. 19, half-angle
# log) of the database to the nearest demo k of one query (blue), and the fitted r(x) of Eq. 21
# that lwr-generalize used for the query (red, --difference-vectors).
# Variables: fmt, out, lib, dir, k (nearest demo), q (query name), s (query, deg).
W = 1000; H = 720
load lib . '/terminal.gp'
set multiplot layout 2,2 title sprintf("Rotation-difference vectors to the nearest demo %s: database (blue), generalized for s = %s deg (red)", k, s) noenhanced
set grid lc rgb '#dddddd'
set xlabel 't [s]'
set key top left box opaque
names = "r_x r_y r_z |r|"
do for [c = 1:4] {
  set ylabel word(names, c) . ' [rad]'
  plot dir . '/dv-db.dat' using 2:(column(c + 2)) with lines lw 1 lc rgb blue title (c == 1 ? 'database, log(q_i * conj(q_k))' : ''), \
       dir . '/dv-gen.dat' using 2:(column(c + 2)) with lines lw 2.5 lc rgb red title (c == 1 ? 'generalized, r(x) of Eq. 21' : '')
  unset key
}
unset multiplot
