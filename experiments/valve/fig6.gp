# Like Fig. 6 of the paper: the orientation of the valve-turning demos (blue) and of the movements
# generalized to new start angles (red, locally constant LWR), with the noise-free truths of the
# queries (black, thin). Variables: fmt, out, lib, dir.
W = 1000; H = 720
load lib . '/terminal.gp'
set multiplot layout 2,2 title "Valve turning: demos (blue), generalized to new start angles (red), exact (black, thin)"
set grid lc rgb '#dddddd'
set xlabel 't [s]'
set key bottom left box opaque
names = "q_w q_x q_y q_z"
do for [c = 1:4] {
  set ylabel word(names, c) . ' [1]'
  plot dir . '/db.dat' using 2:(column(c + 2)) with lines lw 1.2 lc rgb blue title (c == 1 ? 'demos' : ''), \
       dir . '/truth.dat' using 2:(column(c + 2)) with lines lw 0.8 lc rgb 'black' title (c == 1 ? 'exact, at the queries' : ''), \
       dir . '/gen.dat' using 2:(column(c + 2)) with lines lw 2 dt (8,4) lc rgb red title (c == 1 ? 'generalized' : '')
  unset key
}
unset multiplot
