# Inputs read as they stream (issue 18, item 1): a CSV is parsed demo by demo, so a bad row far
# into it is still reported with its file and line, after the demos before it were handed over,
# and no output appears; HDF5 on stdin or through a pipe is copied to a temporary file without a
# name in $TMPDIR and read like a file by path, and that file is gone after success, after an
# error and after SIGINT or SIGTERM.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 40 --rate 100 --no-provenance -o db.csv
make-synthetic slerp --count 40 --rate 100 --no-provenance -o db.h5

# A bad row in the next-to-last demo: its line is found here by awk, not by cdmp.
last_demo=$(awk -F, 'NR > 1 { d = $1 } END { print d }' db.csv)
bad=$(awk -F, -v last="$last_demo" 'NR > 1 && $1 != last { n = NR } END { print n - 3 }' db.csv)
header=$(sed -n 1p db.csv)
column=$(cut -d, -f6 <<< "$header")
awk -F, -v OFS=, -v n="$bad" 'NR == n { $6 = "x" } { print }' db.csv > bad.csv
[ "$bad" -gt 1000 ] || fail "the bad row ($bad) is not far into the file"
expect_status 1 cdmp-fit bad.csv -o out.json
expect_err_match "^cdmp-fit: error: bad.csv:$bad: column $column: 'x' is not a number$"
[ ! -e out.json ] || fail "cdmp-fit wrote out.json although the input had a bad row"
[ -z "$(ls -A | grep '\.tmp\.')" ] || fail "a temporary output file was left: $(ls -A)"
cat bad.csv | expect_status 1 cdmp-fit - -o out.json
expect_err_match "^cdmp-fit: error: <stdin>:$bad: column $column: 'x' is not a number$"
[ ! -e out.json ] || fail "cdmp-fit wrote out.json from a piped input with a bad row"
expect_status 2 quat-diff bad.csv db.csv  # trouble, as diff(1)
expect_err_match "^quat-diff: error: bad.csv:$bad: column $column: 'x' is not a number$"

# The same DMPs from a CSV by path, through a pipe, and from the HDF5 file in every mode.
mkdir spool
export TMPDIR=$PWD/spool
cdmp-fit db.csv --no-provenance -o by_path.json
cat db.csv | cdmp-fit - --no-provenance -o csv_pipe.json
cmp by_path.json csv_pipe.json || fail "a piped CSV fits differently from the file by path"
cdmp-fit db.h5 --no-provenance -o h5_path.json
cdmp-fit - --no-provenance -o h5_stdin.json < db.h5
cat db.h5 | cdmp-fit - --no-provenance -o h5_pipe.json
cmp h5_path.json h5_stdin.json || fail "HDF5 on stdin fits differently from the file by path"
cmp h5_path.json h5_pipe.json || fail "HDF5 through a pipe fits differently from the file by path"
cmp h5_path.json by_path.json || fail "the HDF5 and CSV databases fit differently"
cat db.h5 | quat-diff - db.csv > /dev/null || fail "quat-diff of a piped HDF5 against its CSV differs"
[ -z "$(ls -A spool)" ] || fail "the spool folder is not empty after success: $(ls -A spool)"

# After an error: a truncated HDF5 file through a pipe.
head -c 100000 db.h5 | expect_status 1 cdmp-fit - -o out.json
expect_err_match '^cdmp-fit: error: <stdin>: not a readable HDF5 file \(truncated or corrupted\?\)$'
[ -z "$(ls -A spool)" ] || fail "the spool folder is not empty after an error: $(ls -A spool)"

# A spool folder that does not exist: one line naming it.
TMPDIR=$PWD/missing expect_status 1 cdmp-fit - -o out.json < db.h5
expect_err_match "^cdmp-fit: error: cannot create a temporary file in $PWD/missing for <stdin>: No such file or directory$"

# After SIGINT and SIGTERM: while the pipe is being copied (half the file written, the writer
# waiting) and while the demos are fitted (the whole file given). The fits estimate derivatives
# with a wide fixed smoothing so that they take seconds, not a time near the signal's 0.5 s
# (400 default fits take about that since the basis search got cheaper).
make-synthetic slerp --count 400 --rate 500 --no-provenance -o big.h5
for signal in INT TERM; do
  for part in half whole; do
    rm -f fifo && mkfifo fifo
    set -m  # job control: a background job that does not ignore SIGINT
    cdmp-fit - --no-recorded-derivatives --smooth 0.5 -o out.json < fifo 2> signal.err &
    pid=$!
    set +m
    exec 3> fifo
    if [ "$part" = half ]; then
      head -c 1000000 big.h5 >&3
    else
      cat big.h5 >&3
      exec 3>&-
    fi
    sleep 0.5
    kill -s "$signal" "$pid"
    status=0
    wait "$pid" || status=$?
    exec 3>&- 2> /dev/null || true
    [ "$status" -ne 0 ] || fail "cdmp-fit was not stopped by SIG$signal ($part)"
    [ -z "$(ls -A spool)" ] || fail "SIG$signal ($part) left $(ls -A spool) in the spool folder"
    [ ! -e out.json ] || fail "SIG$signal ($part) left out.json"
  done
done
echo "streaming: ok"
