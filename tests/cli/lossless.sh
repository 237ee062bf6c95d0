# Nothing is ever lost (issue 13, item 1): an output that is one of a tool's inputs, or another of
# its outputs, is refused with status 2 and one line naming both; SIGINT, SIGTERM and SIGHUP
# leave no temporary file and no half-written or replaced target.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

# unchanged FILE: FILE still has the content saved in FILE.orig.
unchanged() { cmp -s "$1" "$1.orig" || fail "$1 was changed"; }

# --- an output that is an input ---------------------------------------------------------------
make-synthetic slerp --count 3 --rate 100 -o db.csv --query-table q.csv
printf 'name,s0\nq1,40\n' >queries.csv
cdmp-fit db.csv -o db.json
for f in db.csv q.csv queries.csv db.json; do cp "$f" "$f.orig"; done
ln db.csv hard.csv
ln -s db.csv soft.csv
mkdir sub

expect_status 2 cdmp-fit db.csv -o db.csv
expect_err_match "^cdmp-fit: error: output 'db.csv' \(-o\) is the input 'db.csv'; choose another output name"
unchanged db.csv
expect_status 2 cdmp-fit db.csv -o ./db.csv
expect_err_match "output '\./db\.csv' \(-o\) is the input 'db\.csv'"
expect_status 2 cdmp-fit db.csv -o hard.csv
expect_err_match "output 'hard\.csv' \(-o\) is the input 'db\.csv'"
expect_status 2 cdmp-fit soft.csv -o db.csv
expect_err_match "output 'db\.csv' \(-o\) is the input 'soft\.csv'"
expect_status 2 cdmp-fit db.csv -o sub/../db.csv
expect_status 2 cdmp-fit db.csv -o x.json --residuals-file db.csv
expect_err_match "output 'db\.csv' \(--residuals-file\) is the input 'db\.csv'"
expect_status 2 cdmp-fit db.csv -o r.csv --residuals-file ./r.csv
expect_err_match "output '\./r\.csv' \(--residuals-file\) is the output 'r\.csv' \(-o\)"
[ ! -e r.csv ] || fail "a refused cdmp-fit created its output"
unchanged db.csv

expect_status 2 cdmp-run db.json -o db.json
expect_err_match "^cdmp-run: error: output 'db\.json' \(-o\) is the input 'db\.json'"
unchanged db.json

expect_status 2 lwr-generalize db.csv --query-table q.csv --query 40 --trajectory db.csv
expect_err_match "^lwr-generalize: error: output 'db\.csv' \(--trajectory\) is the input 'db\.csv'"
expect_status 2 lwr-generalize db.csv --query-table q.csv --query 40 -o q.csv
expect_err_match "output 'q\.csv' \(-o\) is the input 'q\.csv' \(--query-table\)"
expect_status 2 lwr-generalize db.csv --query-table q.csv --queries queries.csv \
  --difference-vectors queries.csv
expect_err_match "output 'queries\.csv' \(--difference-vectors\) is the input 'queries\.csv' \(--queries\)"
expect_status 2 lwr-generalize db.csv --query-table q.csv --query 40 -o g.json --trajectory g.json
expect_err_match "output 'g\.json' \(--trajectory\) is the output 'g\.json' \(-o\)"

expect_status 2 quat-diff db.csv db.csv --per-sample hard.csv
expect_err_match "^quat-diff: error: output 'hard\.csv' \(--per-sample\) is the input 'db\.csv' \(A\)"
expect_status 2 quat-diff db.csv - --per-sample soft.csv <db.csv
expect_err_match "output 'soft\.csv' \(--per-sample\) is the input 'db\.csv' \(A\)"

expect_status 2 make-synthetic slerp --count 3 -o t.csv --query-table ./t.csv
expect_err_match "^make-synthetic: error: output '\./t\.csv' \(--query-table\) is the output 't\.csv' \(-o\)"
[ ! -e t.csv ] || fail "a refused make-synthetic created its output"
for f in db.csv q.csv queries.csv db.json; do unchanged "$f"; done

# What stays allowed: stdin as an input, devices as outputs, distinct files.
expect_status 0 cdmp-fit - -o fit.json <db.csv
expect_status 0 lwr-generalize db.csv --query-table q.csv --query 40 -o /dev/null --trajectory /dev/null
expect_status 0 cdmp-fit db.csv -o new.json --residuals-file new.csv

# --- one write(2) per error line ----------------------------------------------------------------
# strace(1) lists the tool's writes: the whole line, its end included, goes out in one, so that the
# errors of two tools in a pipeline cannot interleave within a line.
command -v strace >/dev/null 2>&1 || fail "strace(1) is not installed (Debian: strace)"
one_write() {  # one_write REGEX CMD...: CMD writes stderr once, a line matching REGEX
  local regex=$1
  shift
  # LeakSanitizer cannot run under ptrace and says so on stderr: off for the traced run (a
  # sanitized build; elsewhere the variable is unused).
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    strace -f -qq -e trace=write -e signal=none -s 400 -o trace.txt "$@" >/dev/null 2>&1 || true
  [ "$(grep -c 'write(2, ' trace.txt)" -eq 1 ] || { cat trace.txt >&2; fail "'$*': not one write"; }
  grep -Eq "write\(2, \"$regex\\\\n\", [0-9]+\) = [0-9]+$" trace.txt ||
    { cat trace.txt >&2; fail "'$*': the write is not the whole line"; }
}
one_write "cdmp-fit: error: output 'db.csv' .*choose another output name.*" cdmp-fit db.csv -o db.csv
one_write "cdmp-run: error: cannot open no-such.json: .*" cdmp-run no-such.json
one_write "quat-diff: error: .*not a trajectory file.*" quat-diff db.json db.csv
unchanged db.csv

# --- a signal mid-write -----------------------------------------------------------------------
# interrupted SIGNAL COUNT: make-synthetic writes a COUNT-demo database to big.csv, where a file
# big.csv already is; SIGNAL is sent once its temporary file exists, so the tool is known to be
# mid-write. Prints "early" (and leaves things as they are) when the tool finished first.
interrupted() {
  local signal=$1 count=$2 pid status waited=0
  # A script's background jobs start with SIGINT ignored; env gives the tool the default action.
  env --default-signal=INT,TERM,HUP make-synthetic slerp --count "$count" --rate 2000 \
    -o big.csv 2>big.err &
  pid=$!
  until ls -a | grep -q '^\.big\.csv\.tmp\.'; do
    if ! kill -0 "$pid" 2>/dev/null; then
      wait "$pid" || true
      echo early
      return 0
    fi
    sleep 0.01
    waited=$((waited + 1))
    [ "$waited" -lt 6000 ] || { kill -KILL "$pid"; fail "no temporary file after 60 s"; }
  done
  kill -s "$signal" "$pid"
  status=0
  wait "$pid" || status=$?
  echo "$status"
}

for signal in TERM INT HUP; do
  printf 'the old content\n' >big.csv
  cp big.csv big.csv.orig
  count=200
  while status=$(interrupted "$signal" "$count") && [ "$status" = early ]; do
    [ "$count" -lt 200000 ] || fail "make-synthetic always finished before SIG$signal"
    count=$((count * 4))
    printf 'the old content\n' >big.csv
  done
  number=$(kill -l "$signal")
  [ "$status" -eq $((128 + number)) ] || { cat big.err >&2; fail "SIG$signal: status $status"; }
  if ls -a | grep -q '\.tmp\.'; then ls -a >&2; fail "SIG$signal left a temporary file"; fi
  unchanged big.csv
done

# A target that did not exist is not created.
rm big.csv
count=200
while status=$(interrupted TERM "$count") && [ "$status" = early ]; do
  rm -f big.csv
  [ "$count" -lt 200000 ] || fail "make-synthetic always finished before SIGTERM"
  count=$((count * 4))
done
[ "$status" -eq 143 ] || fail "SIGTERM: status $status"
[ ! -e big.csv ] || fail "an interrupted make-synthetic created its output"
if ls -a | grep -q '\.tmp\.'; then ls -a >&2; fail "SIGTERM left a temporary file"; fi

echo "lossless: all checks passed"
