# Shared helpers for the CLI tests (sourced, not run). Every CLI test runs the built tools by
# path, checks exit codes and messages, and works in its own scratch folder.
set -euo pipefail
: "${CDMP_BIN:?CDMP_BIN must name the build folder with the tools}"
: "${CDMP_SOURCE_DIR:?CDMP_SOURCE_DIR must name the source tree}"
: "${CDMP_TMP:=$(mktemp -d)}"
rm -rf "$CDMP_TMP" && mkdir -p "$CDMP_TMP"
cd "$CDMP_TMP"
export PATH="$CDMP_BIN:$PATH"

fail() { echo "FAIL: $*" >&2; exit 1; }

# expect_status N cmd...: run cmd, fail unless its exit status is N. Keeps stdout/stderr in
# $CDMP_TMP/last.out and last.err for later checks.
expect_status() {
  local want=$1; shift
  local got=0
  "$@" >last.out 2>last.err || got=$?
  [ "$got" -eq "$want" ] || { cat last.err >&2; fail "'$*' exited $got, expected $want"; }
}

# expect_err_match REGEX: the last command's stderr is one line matching REGEX.
expect_err_match() {
  local lines
  lines=$(wc -l <last.err)
  [ "$lines" -eq 1 ] || { cat last.err >&2; fail "expected one line on stderr, got $lines"; }
  grep -Eq -- "$1" last.err || { cat last.err >&2; fail "stderr does not match '$1'"; }
}

# python_with_h5py: prints a python3 that can import h5py. It may be the system one only
# (Debian's python3-h5py) when another python3 comes first on PATH.
python_with_h5py() {
  local candidate
  for candidate in python3 /usr/bin/python3; do
    if command -v "$candidate" >/dev/null 2>&1 && "$candidate" -c 'import h5py' 2>/dev/null; then
      echo "$candidate"
      return 0
    fi
  done
  fail "no python3 with h5py found (Debian: apt-get install python3-h5py)"
}

# on_terminal LOG CMD...: run CMD with stdin, stdout and stderr on a pseudo-terminal (script(1),
# util-linux), keeping what it printed there in LOG; fails unless CMD exits 0.
on_terminal() {
  local log=$1; shift
  command -v script >/dev/null 2>&1 || fail "script(1) is not installed (Debian: bsdutils)"
  local cmd
  cmd=$(printf '%q ' "$@")
  script -qe -c "$cmd" "$log.raw" </dev/null >/dev/null || fail "'$*' failed on a terminal"
  # script(1) frames the log with its own start and end lines.
  grep -v '^Script \(started\|done\) on ' "$log.raw" >"$log" || true
}
