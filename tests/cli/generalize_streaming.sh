# lwr-generalize prepares its database as the demos stream (issue 18, item 1): with --basis auto
# (the default) it reads the demos twice, each demo's N first and then the fits with the largest,
# so stdin and pipes are copied once to a temporary file in $TMPDIR; with -N given it reads
# them once. Either way the DMPs are the ones of the database read by path, byte for byte; a bad
# row far into a piped CSV is reported with its line and no output is written; the temporary file
# is gone after success, after an error and after SIGTERM.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 30 --rate 100 --no-provenance -o db.csv
make-synthetic slerp --count 30 --rate 100 --no-provenance -o db.h5
mkdir spool
export TMPDIR=$PWD/spool

# every_mode NAME OPTIONS...: lwr-generalize of the database by path, on stdin and through a
# pipe as HDF5, through a pipe as CSV and from a named pipe (a path that is not a regular file);
# all must write the same bytes.
every_mode() {
  local name=$1; shift
  lwr-generalize db.h5 --query 40.5 -q --no-provenance "$@" -o "$name.path.json"
  lwr-generalize - --query 40.5 -q --no-provenance "$@" -o "$name.stdin.json" < db.h5
  cat db.h5 | lwr-generalize - --query 40.5 -q --no-provenance "$@" -o "$name.pipe.json"
  lwr-generalize db.csv --query 40.5 -q --no-provenance "$@" -o "$name.csv.json"
  cat db.csv | lwr-generalize - --query 40.5 -q --no-provenance "$@" -o "$name.csv_pipe.json"
  rm -f fifo && mkfifo fifo
  cat db.h5 > fifo &
  lwr-generalize fifo --query 40.5 -q --no-provenance "$@" -o "$name.fifo.json"
  wait
  for mode in stdin pipe csv csv_pipe fifo; do
    cmp "$name.path.json" "$name.$mode.json" ||
      fail "$name: the database read as $mode generalizes differently from db.h5 by path"
  done
  [ -z "$(ls -A spool)" ] || fail "$name: the spool folder is not empty after success: $(ls -A spool)"
}
every_mode auto
every_mode fixed -N 25
grep -q '"N": 25,' fixed.path.json || fail "-N 25 did not give N = 25: $(head -c 300 fixed.path.json)"
cmp -s auto.path.json fixed.path.json && fail "--basis auto and -N 25 wrote the same DMP"

# The held path (the automatic bandwidth keeps the demos to compare with) prepares the same
# database: with the bandwidth it chose (from the provenance, all digits) given by hand, the
# streamed preparation writes the same bytes.
lwr-generalize db.h5 --query 40.5 --bandwidth auto -q -o held_provenance.json
bandwidth=$(sed -n 's/^ *"bandwidth": \([0-9.e+-]*\),\{0,1\}$/\1/p' held_provenance.json)
[ -n "$bandwidth" ] || fail "no bandwidth in the provenance of held_provenance.json"
lwr-generalize db.h5 --query 40.5 --bandwidth auto -q --no-provenance -o held.json
lwr-generalize db.h5 --query 40.5 --bandwidth "$bandwidth" -q --no-provenance -o given.json
cmp held.json given.json || fail "the held and the streamed preparation differ (bandwidth $bandwidth)"

# A bad row in the last demo of a piped CSV: found in the first read, named with its line; no
# output, no temporary file left.
last_demo=$(awk -F, 'NR > 1 { d = $1 } END { print d }' db.csv)
bad=$(awk -F, -v last="$last_demo" 'NR > 1 && $1 == last { n = NR } END { print n - 3 }' db.csv)
header=$(sed -n 1p db.csv)
column=$(cut -d, -f6 <<< "$header")
awk -F, -v OFS=, -v n="$bad" 'NR == n { $6 = "x" } { print }' db.csv > bad.csv
for basis in auto 25; do
  cat bad.csv | expect_status 1 lwr-generalize - --query 40.5 -N "$basis" -o out.json
  expect_err_match "^lwr-generalize: error: <stdin>:$bad: column $column: 'x' is not a number$"
  [ ! -e out.json ] || fail "-N $basis: out.json written from a piped database with a bad row"
  [ -z "$(ls -A spool)" ] || fail "-N $basis: the spool folder is not empty after an error"
done

# Errors of the preparation, not of the reading, through a pipe: a query table without a row for
# the last demo, and demos without a query; each one line naming its file, no output.
awk -F, -v OFS=, '/^#/ { print; next } { NF = NF - 1; print }' db.csv > db_noq.csv
awk -F, -v last="$last_demo" 'NR == 1 { print "demo,s0" } NR > 1 && $1 != last && !seen[$1]++ { print $1 "," $NF }' \
  db.csv > short_table.csv
[ "$(wc -l < short_table.csv)" -eq 30 ] || fail "short_table.csv: $(wc -l < short_table.csv) lines, expected 30"
cat db_noq.csv | expect_status 1 lwr-generalize - --query-table short_table.csv --query 40.5 -o out.json
expect_err_match "^lwr-generalize: error: short_table.csv: no row for demo '$last_demo' of <stdin>$"
[ ! -e out.json ] || fail "out.json written with a query table that lacks a demo"
cat db_noq.csv | expect_status 1 lwr-generalize - --query 40.5 -o out.json
expect_err_match "^lwr-generalize: error: <stdin>: demo '?[^ ]+'? has no query"
[ ! -e out.json ] || fail "out.json written from a database without queries"
[ -z "$(ls -A spool)" ] || fail "the spool folder is not empty after the errors: $(ls -A spool)"

# SIGTERM while the database on stdin is copied or its demos fitted: no output, no spool.
make-synthetic slerp --count 600 --rate 500 --no-provenance -o big.h5
lwr-generalize - --query 45 -o out.json < big.h5 2> /dev/null &
pid=$!
sleep 0.5
kill -s TERM "$pid"
status=0
wait "$pid" || status=$?
[ "$status" -ne 0 ] || fail "lwr-generalize was not stopped by SIGTERM (it took under half a second?)"
[ -z "$(ls -A spool)" ] || fail "SIGTERM left $(ls -A spool) in the spool folder"
[ ! -e out.json ] || fail "SIGTERM left out.json"
echo "generalize_streaming: ok"
