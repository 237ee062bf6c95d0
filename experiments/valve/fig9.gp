# Like Fig. 9 of the paper: the positions of the valve-turning demos (blue) and of the generalized
# movements (red), with the exact ones (black, thin); the fourth panel is the path seen from above.
# Variables: fmt, out, lib, dir.
W = 1000; H = 720
load lib . '/terminal.gp'
set multiplot layout 2,2 title "Valve turning, positions: demos (blue), generalized (red), exact (black, thin)"
set grid lc rgb '#dddddd'
set xlabel 't [s]'
set key bottom left box opaque
names = "p_x p_y p_z"
do for [c = 1:3] {
  set ylabel word(names, c) . ' [m]'
  plot dir . '/db.dat' using 2:(column(c + 6)) with lines lw 1.2 lc rgb blue title (c == 1 ? 'demos' : ''), \
       dir . '/truth.dat' using 2:(column(c + 6)) with lines lw 0.8 lc rgb 'black' title (c == 1 ? 'exact' : ''), \
       dir . '/gen.dat' using 2:(column(c + 6)) with lines lw 2 dt (8,4) lc rgb red title (c == 1 ? 'generalized' : '')
  unset key
}
set xlabel 'p_x [m]'; set ylabel 'p_y [m]'
set size ratio -1
plot dir . '/db.dat' using 7:8 with lines lw 1.2 lc rgb blue notitle, \
     dir . '/truth.dat' using 7:8 with lines lw 0.8 lc rgb 'black' notitle, \
     dir . '/gen.dat' using 7:8 with lines lw 2 dt (8,4) lc rgb red notitle
unset multiplot
