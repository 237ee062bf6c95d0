# The files on which libhdf5 1.10.8 itself faults (fuzz/known-libhdf5/, found by fuzz-hdf5): every
# reading tool ends with one line naming the file and its failure status, leaves no output, and
# is never killed by the fault (io::Hdf5Deadline). Under a sanitizer the sanitizer reports these
# faults inside the library instead, by design, so the check runs in the plain builds only.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

if [ "${CDMP_SANITIZED:-0}" = 1 ]; then
  echo "note: not run under a sanitizer (it reports the faults inside libhdf5 itself)"
  exit 0
fi
known="$CDMP_SOURCE_DIR/fuzz/known-libhdf5"
count=0
for file in "$known"/*.h5; do
  name=$(basename "$file")
  cp "$file" "$name"
  expect_status 1 cdmp-fit "$name" -o out.json
  expect_err_match "^cdmp-fit: error: $name"
  expect_status 1 cdmp-fit - -o out.json <"$name"
  expect_err_match "^cdmp-fit: error: <stdin>"
  expect_status 1 lwr-generalize "$name" --query 1 -o out.json
  expect_err_match "^lwr-generalize: error: $name"
  expect_status 2 quat-diff "$name" "$name"
  expect_err_match "^quat-diff: error: $name"
  [ ! -e out.json ] || fail "an output file was left after $name"
  count=$((count + 1))
done
[ "$count" -ge 3 ] || fail "expected at least 3 files in fuzz/known-libhdf5, found $count"
# The one that faults (a buffer overrun in H5T_convert) says so.
expect_status 1 cdmp-fit vlen-string-overlap.h5 -o out.json
expect_err_match "the HDF5 library crashed reading this file"
