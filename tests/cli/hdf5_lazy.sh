# libhdf5 is set up only when an HDF5 file is read (issue 18, start-up): the tools use its C API,
# which sets itself up at its first call, not its C++ API, whose static constructors did so at
# every start. valgrind's callgrind records every function a run enters: H5_init_library must be
# absent from --version and from CSV-only work, and present when an HDF5 file is read (the check
# is seen to see it).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

if [ "${CDMP_SANITIZED:-0}" = 1 ]; then
  echo "note: not run under a sanitizer (valgrind does not run sanitized programs)"
  exit 0
fi
command -v valgrind >/dev/null || fail "valgrind is not installed (scripts/packages.txt)"

# sets_up_hdf5 CMD...: runs CMD under callgrind; succeeds when it entered H5_init_library.
sets_up_hdf5() {
  valgrind --tool=callgrind --callgrind-out-file=cg.out "$@" >/dev/null 2>valgrind.err ||
    { cat valgrind.err >&2; fail "'$*' failed under valgrind"; }
  grep -q 'H5_init_library' cg.out
}

make-synthetic slerp --count 1 --rate 10 --no-provenance -o d.csv
make-synthetic slerp --count 1 --rate 10 --no-provenance -o d.h5
cdmp-fit d.csv -o d.json
without_hdf5=("cdmp-fit --version" "cdmp-fit d.csv -o fit.json" "cdmp-run d.json --dt 0.01"
  "quat-diff d.csv d.csv" "lwr-generalize --version")
for cmd in "${without_hdf5[@]}"; do
  # shellcheck disable=SC2086  # the command line is split into its words on purpose
  if sets_up_hdf5 $cmd; then fail "'$cmd' set up libhdf5 without an HDF5 file"; fi
done
sets_up_hdf5 cdmp-fit d.h5 -o fit.json || fail "reading d.h5 did not enter H5_init_library"
sets_up_hdf5 cdmp-fit - -o fit.json <d.h5 || fail "reading d.h5 on stdin did not enter H5_init_library"

# No tool links HDF5's C++ library.
for tool in cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic; do
  # grep -c reads all of nm's output: with grep -q, nm died of SIGPIPE at a match and pipefail
  # turned the match into a pass.
  if nm -C "$CDMP_BIN/$tool" | grep -c ' H5::' >/dev/null; then fail "$tool links HDF5's C++ library"; fi
done
