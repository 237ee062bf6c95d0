# Like Fig. 8 of the paper: the rotation-difference vectors r = log(q_i * conj(q_k)) (Eq. 19,
# half-angle log) of the valve demos to the nearest demo k of one query, each demo at its own
# phases (blue), and the generalized one (red). Variables: fmt, out, lib, dir, k, s (query, deg).
W = 1000; H = 720
load lib . '/terminal.gp'
set multiplot layout 2,2 title sprintf("Valve turning: difference vectors to the nearest demo %s, database (blue), generalized for s = %s deg (red)", k, s) noenhanced
set grid lc rgb '#dddddd'
set xlabel 't [s]'
set key top left box opaque
names = "r_x r_y r_z |r|"
do for [c = 1:4] {
  set ylabel word(names, c) . ' [rad]'
  plot dir . '/dv-db.dat' using 2:(column(c + 2)) with lines lw 1 lc rgb blue title (c == 1 ? 'demos, log(q_i * conj(q_k))' : ''), \
       dir . '/dv-gen.dat' using 2:(column(c + 2)) with lines lw 2.5 lc rgb red title (c == 1 ? 'generalized, log(q * conj(q_k))' : '')
  unset key
}
unset multiplot
