# results.csv of the real-data experiment -> its table: per dataset and configuration the mean over
# the left-out demos of the timed RMS errors, beside the three baselines, and the ratio to the
# nearest demo; then the robotasks datasets averaged over the tasks per query kind. Each
# configuration is averaged over the demos it generalized, and so are the baselines beside it
# (failed: how many it could not); a task where it generalized none is left out of its mean over
# the tasks (tasks: how many count). After the configurations, own-path: the reference of timing
# alone, each left-out demo's own recording re-timed to the kernel-weighted mean duration of the
# others (the same for every configuration: over all the demos, the baselines beside it too).
# Variables: configs, the configurations in the order of the table; kind, timed (the columns
# from 5) or shape (from 13).
BEGIN {
  FS = ","; nc = split(configs, cs, " "); o0 = kind == "shape" ? 8 : 0
  # own-path's columns: RMS orientation and position from 23 (timed) or 25 (shape), max 27 or 28
  cs[nc + 1] = "own-path"; own0 = kind == "shape" ? 20 : 18; ownmax = kind == "shape" ? 28 : 27
}
NR == 1 { next }
{
  key = $1 SUBSEP $2 SUBSEP $3
  if (!($1 in dseen)) { dseen[$1]; ds[++nd] = $1 }
  if ($4 != 1) bad[key] = 1
  for (c = 5; c <= 12; c++) v[$1, $2, $3, c] = $(c + o0)
  if (!(($1, $3) in kseen)) {
    kseen[$1, $3]; dn[$1]++; dd[$1, dn[$1]] = $3
    for (c = 5; c <= 12; c++) v[$1, "own-path", $3, c] = c <= 6 ? $(c + own0) : $(c + o0)
    if ($1 ~ /^valve-/ && $ownmax + 0 > vmax[$1, "own-path"]) vmax[$1, "own-path"] = $ownmax + 0
  }
  if ($4 != 1) failed[$1, $2]++
  # the valve target: the largest max orientation error over the demos (whole movement)
  mc = kind == "shape" ? 22 : 21
  if ($1 ~ /^valve-/ && $4 == 1 && $mc + 0 > vmax[$1, $2]) vmax[$1, $2] = $mc + 0
}
function mean(d, cfg, c,   i, s, m) {
  s = 0; m = 0
  # a kernel-weighted mean of no demo (none inside the kernel) is nan: left out of its column
  for (i = 1; i <= dn[d]; i++) if (!((d SUBSEP cfg SUBSEP dd[d, i]) in bad) && v[d, cfg, dd[d, i], c] !~ /nan/) {
    s += v[d, cfg, dd[d, i], c]; m++ }
  return m ? s / m : "nan"
}
function line(label, d, cfg, o, p, no, np, ko, kp, mo, mp, f, extra) {
  if (o == "nan") { printf "%-28s %-13s %s | %d%s\n", label, cfg, "(no demo generalized)", f, extra; return }
  printf "%-28s %-13s %7.2f %7.2f %7.2f %7.2f %6.2f | %7.1f %7.1f %7.1f %7.1f %6.2f | %d%s\n", label, cfg, \
    o, no, ko, mo, o / no, p, np, kp, mp, p / np, f, extra
}
END {
  if (kind == "shape") {
    print "Leave-one-out, shape-only RMS error: the left-out demo aligned to each prediction by DTW (mean over demos)"
  } else {
    print "Leave-one-out, timed RMS error against the left-out demo on its own time stamps (mean over demos)"
  }
  print "near = the nearest other demo, kmean = kernel-weighted mean of the others, mean = their plain mean"
  printf "%-28s %-13s %7s %7s %7s %7s %6s | %7s %7s %7s %7s %6s | %s\n", "dataset", "config", \
    "ori_deg", "near", "kmean", "mean", "x_near", "pos_mm", "near", "kmean", "mean", "x_near", "failed"
  for (i = 1; i <= nd; i++) {
    d = ds[i]
    for (j = 1; j <= nc + 1; j++) {
      c = cs[j]
      line(d, d, c, mean(d, c, 5), mean(d, c, 6), mean(d, c, 7), mean(d, c, 8), mean(d, c, 9), \
        mean(d, c, 10), mean(d, c, 11), mean(d, c, 12), failed[d, c] + 0)
      if (d !~ /^valve-/) {
        k = d; sub(/^.*-/, "", k)
        if (!(k in kindseen)) { kindseen[k]; kinds[++nk] = k }
        tf[k, c] += failed[d, c]
        if (mean(d, c, 5) == "nan") continue
        for (col = 5; col <= 12; col++) tot[k, c, col] += mean(d, c, col)
        nt[k, c]++
      }
    }
  }
  if (("valve-angle" in dseen) && ("valve-flat" in dseen)) {
    print ""
    print "valve, largest max orientation error over the left-out demos, rad (the target: angle <= 2 x flat)"
    print "own-path = each left-out demo's own recording re-timed to the duration the others predict"
    printf "%-16s %9s %9s %7s %9s\n", "config", "angle", "flat", "ratio", "2x_flat"
    for (j = 1; j <= nc + 1; j++) {
      c = cs[j]
      # own-path's flat figure is zero by construction (one duration): no ratio
      r = (vmax["valve-flat", c] > 1e-9) ? sprintf("%.2f", vmax["valve-angle", c] / vmax["valve-flat", c]) : "-"
      printf "%-16s %9.4f %9.4f %7s %9.4f\n", c, vmax["valve-angle", c], vmax["valve-flat", c], r, \
        2 * vmax["valve-flat", c]
    }
  }
  print ""
  print "robotasks, mean over the tasks (the target: ori_deg x_near <= 0.85 for the better query)"
  for (i = 1; i <= nk; i++) for (j = 1; j <= nc + 1; j++) {
    k = kinds[i]; c = cs[j]; t = nt[k, c]
    if (!t) { line("robotasks-" k, "", c, "nan", 0, 0, 0, 0, 0, 0, 0, tf[k, c], ""); continue }
    line("robotasks-" k, "", c, tot[k, c, 5] / t, tot[k, c, 6] / t, tot[k, c, 7] / t, \
      tot[k, c, 8] / t, tot[k, c, 9] / t, tot[k, c, 10] / t, tot[k, c, 11] / t, \
      tot[k, c, 12] / t, tf[k, c], " (tasks: " t ")")
  }
}
