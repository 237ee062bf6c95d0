# results.csv of the valve experiment -> its table: per query the generalized duration and the
# errors against the noise-free truth (over the whole movement at equal phase, and at the start),
# for every method and the nearest-demo baseline. Variable bw: the line lwr-generalize printed.
BEGIN { FS = ","; split("constant linear naive nearest", ms, " ") }
NR == 1 { next }
{
  q = $2; m = $1
  if (!(q in seen)) { seen[q]; order[++n] = q }
  ang[q] = $3; near[q] = $4; v[q, m, 1] = $6; v[q, m, 2] = $7 * 1000; v[q, m, 3] = $8; v[q, m, 4] = $9 * 1000
  if (m == "constant") tau[q] = $5
  if ($10 != "nan" && $10 > nd) nd = $10
  for (c = 1; c <= 4; c++) if (v[q, m, c] > w[m, c]) w[m, c] = v[q, m, c]
}
function block(title, co, cp,   i, q, j) {
  printf "\n%s\n", title
  printf "%-5s %6s %-8s %6s | %-35s | %s\n", "", "", "", "", "orientation, rad (Eq. 9)", "position, mm"
  printf "%-5s %6s %-8s %6s | %8s %8s %8s %8s | %7s %7s %7s %7s\n", "query", "angle", "nearest", "tau_s", \
    "constant", "linear", "naive", "nearest", "const", "linear", "naive", "nearest"
  for (i = 1; i <= n; i++) { q = order[i]
    printf "%-5s %6s %-8s %6.3f |", q, ang[q], near[q], tau[q]
    for (j = 1; j <= 4; j++) printf " %8.2e", v[q, ms[j], co]; printf " |"
    for (j = 1; j <= 4; j++) printf " %7.2f", v[q, ms[j], cp]; printf "\n" }
  printf "%-5s %6s %-8s %6s |", "worst", "", "", ""
  for (j = 1; j <= 4; j++) printf " %8.2e", w[ms[j], co]; printf " |"
  for (j = 1; j <= 4; j++) printf " %7.2f", w[ms[j], cp]; printf "\n"
}
END {
  sub(/^lwr-generalize: /, "", bw)
  printf "Valve turning: errors against the noise-free truth (%s)\n", bw
  printf "nearest = the nearest demo's own DMP; tau_s = generalized duration (locally constant), nominal as the truth\n"
  block("Max over the movement, at equal phase (the DMP run with the truth's duration)", 1, 2)
  block("At the start (t = 0): where the hand grasps the handle", 3, 4)
  printf "\nmax | |q| - 1 | of the generalized rollouts: %.1e\n", nd
}
