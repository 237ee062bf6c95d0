# Rotation-difference vectors of the paper, Eq. 19: r_j = log(q_A,j * conj(q_B,j)), the half-angle
# quaternion log (Eq. 8) taken the shorter way (q ~ -q). Usage: awk -F, -f diffvec.awk A.csv B.csv
# Samples are paired by their index within each demo of A (-v demo=NAME: only that demo of A); B
# holds one trajectory sampled at the same phases. The time stamps of the pair must agree to within
# -v ttol (default 1e-6 s, times tau_A/tau_B with -v stretch=1, for phase-matched rollouts).
# Output: demo t rx ry rz |r|, one block per demo (two blank lines between demos).
function cols(   i) { for (i = 1; i <= NF; i++) c[FILENAME, $i] = i }
function col(name) { return c[FILENAME, name] }
BEGIN { if (ttol == "") ttol = 1e-6; nb = 0; prev = "" }
/^#/ { next }
FILENAME == ARGV[1] && !ha { cols(); ha = 1; next }
FILENAME == ARGV[2] && !hb { cols(); hb = 1; next }
FILENAME == ARGV[2] {
  nb++
  bt[nb] = $col("t"); bw[nb] = $col("qw"); bx[nb] = $col("qx"); by[nb] = $col("qy"); bz[nb] = $col("qz")
  next
}
{
  # first file: buffered, processed at END once B is read
  na++; at[na] = $col("t"); aw[na] = $col("qw"); ax[na] = $col("qx"); ay[na] = $col("qy"); az[na] = $col("qz")
  ad[na] = col("demo") ? $col("demo") : "trajectory"
}
END {
  j = 0
  for (i = 1; i <= na; i++) {
    if (demo != "" && ad[i] != demo) continue
    if (ad[i] != prev) { if (prev != "") printf "\n\n"; prev = ad[i]; j = 0 }
    j++
    if (j > nb) { print "diffvec.awk: " ARGV[2] " has fewer samples than demo " ad[i] > "/dev/stderr"; exit 2 }
    dt = at[i] - bt[j]; if (dt < 0) dt = -dt
    if (dt > ttol) { printf "diffvec.awk: sample %d of %s at t = %.9g but B at %.9g\n", j, ad[i], at[i], bt[j] > "/dev/stderr"; exit 2 }
    # p = qA * conj(qB), with conj(qB) = (w, -x, -y, -z)
    w1 = aw[i]; x1 = ax[i]; y1 = ay[i]; z1 = az[i]
    w2 = bw[j]; x2 = -bx[j]; y2 = -by[j]; z2 = -bz[j]
    pw = w1*w2 - x1*x2 - y1*y2 - z1*z2
    px = w1*x2 + w2*x1 + y1*z2 - z1*y2
    py = w1*y2 + w2*y1 + z1*x2 - x1*z2
    pz = w1*z2 + w2*z1 + x1*y2 - y1*x2
    if (pw < 0) { pw = -pw; px = -px; py = -py; pz = -pz }
    n = sqrt(px*px + py*py + pz*pz)
    s = (n > 0) ? atan2(n, pw) / n : 0
    printf "%s %.9g %.9g %.9g %.9g %.9g\n", ad[i], at[i], s*px, s*py, s*pz, s*n
  }
}
