#!/usr/bin/env bash
# The libraries as another project uses them: `cmake --install` into a temporary prefix, then
#  - tests/downstream/core (find_package(cdmp), links cdmp::core only) configures, builds and
#    runs, and neither its compile nor its link commands name HDF5 or CLI11;
#  - tests/downstream/io (links cdmp::io) builds and fits a trajectory file;
#  - the pkg-config file cdmp-core compiles and links the same program with plain g++.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
prefix="$CDMP_TMP/prefix"
cmake --install "$CDMP_BIN" --prefix "$prefix" >install.log 2>&1 || { cat install.log >&2; fail "cmake --install"; }
[ -f "$prefix/lib/cmake/cdmp/cdmpConfig.cmake" ] || fail "no CMake package config installed"
[ -f "$prefix/include/cdmp/fit.hpp" ] || fail "headers not installed"
[ -f "$prefix/include/cdmp/io/trajectory_io.hpp" ] || fail "io headers not installed"
for pc in cdmp-core cdmp-io; do
  [ -f "$prefix/lib/pkgconfig/$pc.pc" ] || fail "$pc.pc not installed"
done
# The tools' own headers (CLI11, signal handling) are not part of the package.
if find "$prefix/include" -name 'cli.hpp' | grep -q .; then fail "tools/common headers installed"; fi

# In a sanitizer build the installed libraries are instrumented: the downstream build needs the
# same flags to link.
flags=""
if [ "${CDMP_SANITIZED:-0}" = 1 ]; then flags="-fsanitize=address,undefined,float-cast-overflow"; fi

build_downstream() {  # build_downstream NAME: configure and build tests/downstream/NAME
  local name=$1
  cmake -S "$CDMP_SOURCE_DIR/tests/downstream/$name" -B "ds-$name" -DCMAKE_PREFIX_PATH="$prefix" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >"ds-$name.log" 2>&1 ||
    { cat "ds-$name.log" >&2; fail "downstream $name: configure"; }
  cmake --build "ds-$name" -- VERBOSE=1 >"ds-$name-build.log" 2>&1 ||
    { cat "ds-$name-build.log" >&2; fail "downstream $name: build"; }
}

build_downstream core
ds-core/fit_and_run >core.out || { cat core.out >&2; fail "downstream core program failed"; }
grep -q "max orientation error" core.out || fail "downstream core program printed nothing useful"
if grep -Eiq 'hdf5|CLI11|CLI/' ds-core-build.log ds-core/compile_commands.json; then
  grep -Ei 'hdf5|CLI11|CLI/' ds-core-build.log ds-core/compile_commands.json | head -3 >&2
  fail "a project linking cdmp::core only was built with HDF5 or CLI11"
fi
grep -q 'libcdmp-core.a' ds-core-build.log || fail "the core program did not link libcdmp-core.a"

build_downstream io
"$CDMP_BIN/make-synthetic" slerp --count 3 -o db.h5
ds-io/fit_file db.h5 fitted.json >io.out || fail "downstream io program failed"
grep -qx "3 DMPs" io.out || fail "downstream io program: $(cat io.out)"
"$CDMP_BIN/cdmp-run" fitted.json -o /dev/null || fail "the downstream io program's DMP file does not run"

# pkg-config, without CMake.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
read -r -a pc_flags <<<"$(pkg-config --cflags --libs --static cdmp-core)"
g++ -std=c++17 $flags "$CDMP_SOURCE_DIR/tests/downstream/core/main.cpp" "${pc_flags[@]}" -o pc-core ||
  fail "g++ with pkg-config cdmp-core"
./pc-core >pc.out || fail "the pkg-config build of the core program failed"
echo "downstream: all checks passed"
