# CSV trajectory file -> gnuplot data: the columns named in -v cols=a,b,c (found by name in the
# header row), one block per demo (separated by two blank lines), the demo name first.
# -v demo=NAME keeps only that demo. Comment lines (#) are skipped.
BEGIN { n = split(cols, want, ","); header = 0; prev = "" }
/^#/ { next }
!header {
  for (i = 1; i <= NF; i++) idx[$i] = i
  for (k = 1; k <= n; k++) if (!(want[k] in idx)) { print "blocks.awk: no column " want[k] > "/dev/stderr"; exit 2 }
  dcol = ("demo" in idx) ? idx["demo"] : 0
  header = 1; next
}
{
  d = dcol ? $dcol : "trajectory"
  if (demo != "" && d != demo) next
  if (prev != "" && d != prev) printf "\n\n"
  prev = d
  line = d
  for (k = 1; k <= n; k++) line = line " " $(idx[want[k]])
  print line
}
