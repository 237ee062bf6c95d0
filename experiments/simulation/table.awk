# results.csv -> the experiment's table: the max error of every query for the three methods at the
# figures' bandwidth, then for every bandwidth the worst interior and edge query of each method.
BEGIN { FS = "," }
NR == 1 { next }
{
  m = $1; f = $2; q = $4
  if (f == fig_bw) { e[q, m] = $7; ang[q] = $5; wh[q] = $6; if (!(q in seen)) { seen[q]; order[++nq] = q } }
  if (!((f, m) in hv)) { hv[f, m]; if (!(f in fs)) { fs[f]; forder[++nf] = f; bwd[f] = $3 } }
  k = f SUBSEP m SUBSEP $6
  if (!(k in w) || $7 > w[k]) w[k] = $7
  if ($8 > nd[f, m]) nd[f, m] = $8
}
END {
  printf "Max orientation error (Eq. 9, rad) per query, bandwidth %s x spacing (%s deg)\n", fig_bw, bwd[fig_bw]
  printf "%-5s %9s %-8s %12s %12s %12s\n", "query", "angle_deg", "where", "constant", "linear", "naive"
  for (i = 1; i <= nq; i++) { q = order[i]
    printf "%-5s %9s %-8s %12.3e %12.3e %12.3e\n", q, ang[q], wh[q], e[q, "constant"], e[q, "linear"], e[q, "naive"] }
  printf "\nWorst query by bandwidth (rad); edge/interior ratio; max | |q| - 1 | of the rollouts\n"
  printf "%-9s %-9s %12s %12s %8s %10s\n", "bandwidth", "method", "interior", "edge", "ratio", "norm_dev"
  split("constant linear naive", ms, " ")
  for (j = 1; j <= nf; j++) for (i = 1; i <= 3; i++) { f = forder[j]; m = ms[i]
    if (!((f, m) in hv)) continue
    a = w[f, m, "interior"]; b = w[f, m, "edge"]
    printf "%-9s %-9s %12.3e %12.3e %8.1f %10.1e\n", f "x", m, a, b, (a > 0 ? b / a : 0), nd[f, m] }
}
