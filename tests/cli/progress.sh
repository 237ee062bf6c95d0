# Progress of batch work: cdmp-fit (demos, with one job and with several) and lwr-generalize
# (queries) redraw one line on stderr when it is a terminal, end at N/N and clear it; when stderr
# is a file or a pipe they print nothing there.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 40 --rate 100 -o db.h5
expect_status 0 make-synthetic slerp --count 1 --rate 100 -o one.h5
printf 's0\n' >queries.csv
for angle in $(seq 0 2 60); do printf '%s\n' "$angle" >>queries.csv; done

# check_progress LOG TOOL WHAT TOTAL: LOG (what a terminal showed) has TOOL's progress line at
# TOTAL/TOTAL, redrawn with carriage returns, and ends by clearing it (ESC [ K).
check_progress() {
  local log=$1 tool=$2 what=$3 total=$4
  grep -aq "$tool: $what $total/$total" "$log" || { cat -v "$log" >&2; fail "$tool: no '$what $total/$total' on the terminal"; }
  grep -aq $'\r' "$log" || fail "$tool: the progress line is not redrawn in place"
  local clear=$'\r\033[K'
  [[ "$(cat "$log")" == *"$clear" ]] || { cat -v "$log" >&2; fail "$tool: the progress line is not cleared at the end"; }
}

for jobs in 1 2; do
  on_terminal fit$jobs.log cdmp-fit db.h5 --jobs $jobs --no-provenance -o fit$jobs.json
  check_progress fit$jobs.log cdmp-fit demo 40
  # Not a terminal: nothing on stderr, and the same file.
  expect_status 0 cdmp-fit db.h5 --jobs $jobs --no-provenance -o quiet$jobs.json
  [ ! -s last.err ] || fail "cdmp-fit --jobs $jobs printed on a stderr that is no terminal: $(cat -v last.err)"
  cmp fit$jobs.json quiet$jobs.json || fail "cdmp-fit --jobs $jobs: progress changed the output"
done
cmp fit1.json fit2.json || fail "cdmp-fit: --jobs 1 and --jobs 2 differ"

# One demo: no progress at all.
on_terminal one.log cdmp-fit one.h5 -o one.json
! grep -aq 'cdmp-fit: demo' one.log || fail "cdmp-fit showed progress for a single demo"

on_terminal gen.log lwr-generalize db.h5 -N 10 --queries queries.csv -o gen.json
check_progress gen.log lwr-generalize query 31
expect_status 0 lwr-generalize db.h5 -N 10 --queries queries.csv --quiet -o gen_quiet.json
[ ! -s last.err ] || fail "lwr-generalize --quiet printed on a stderr that is no terminal: $(cat -v last.err)"

# An error during progress: the line is cleared before the one-line error.
printf 's0\n10\n1e400\n' >bad_queries.csv
script -qe -c "$(printf '%q ' lwr-generalize db.h5 -N 10 --queries bad_queries.csv -o bad.json)" \
  bad.log </dev/null >/dev/null && fail "lwr-generalize accepted a query of 1e400"
grep -aq "lwr-generalize: error: .*bad_queries.csv" bad.log || { cat -v bad.log >&2; fail "no error line on the terminal"; }
[ ! -e bad.json ] || fail "lwr-generalize left bad.json after an error"
echo "progress: ok"
