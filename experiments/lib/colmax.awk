# Largest value of the column named by -v col=NAME of a CSV file (columns found by name; comment
# lines skipped), -v demo=NAME: only rows of that demo. Prints "max norm_dev", norm_dev being the
# largest | |q| - 1 | over the rows when the file has qw,qx,qy,qz columns (else nan).
/^#/ { next }
!h { for (i = 1; i <= NF; i++) c[$i] = i; h = 1
     if (!(col in c)) { print "colmax.awk: no column " col > "/dev/stderr"; exit 2 }
     hasq = ("qw" in c) && ("qx" in c) && ("qy" in c) && ("qz" in c); next }
{
  if (demo != "" && ("demo" in c) && $(c["demo"]) != demo) next
  v = $(c[col]) + 0; if (!seen || v > m) m = v; seen = 1
  if (hasq) { nq = sqrt($(c["qw"])^2 + $(c["qx"])^2 + $(c["qy"])^2 + $(c["qz"])^2) - 1
              if (nq < 0) nq = -nq; if (nq > nd) nd = nq }
}
END { if (!seen) { print "colmax.awk: no rows" > "/dev/stderr"; exit 2 }
      printf "%.6e %s\n", m, hasq ? sprintf("%.3e", nd) : "nan" }
