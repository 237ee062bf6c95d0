#!/usr/bin/env bash
# Every #include points the way of ARCHITECTURE.md (core <- io <- tools/common <- tools), checked
# by layers.py over the source tree; and the checker itself fails on a tree with a wrong include
# of each kind, so a pass means something.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
checker="$CDMP_SOURCE_DIR/tests/cli/layers.py"

python3 "$checker" "$CDMP_SOURCE_DIR" >layers.out || { cat layers.out >&2; fail "includes point the wrong way"; }

# A small tree with one violation per rule: each must be reported.
mkdir -p bad/include/cdmp/io bad/src/core bad/src/io bad/tools/common bad/tools/a bad/tools/b bad/python/src
printf '#include "cdmp/io/trajectory_io.hpp"\n' >bad/src/core/x.cpp
printf '#include <CLI/CLI.hpp>\n' >bad/src/core/y.cpp
printf '#include <fmt/format.h>\n' >bad/include/cdmp/z.hpp
printf '#include <nanoflann.hpp>\n' >bad/include/cdmp/t.hpp
printf '#include <unsupported/Eigen/FFT>\n' >bad/include/cdmp/f.hpp
printf '#include "common/cli.hpp"\n' >bad/src/io/w.cpp
printf '#include <H5Cpp.h>\n' >bad/include/cdmp/io/v.hpp
printf '#include "../core/x.hpp"\n' >bad/src/io/u.cpp
printf '#include "tools/b/b.hpp"\n' >bad/tools/a/a.cpp
printf '#include "common/fit_options.hpp"\n' >bad/python/src/s.cpp
printf '#include <H5Cpp.h>\n' >bad/python/src/r.cpp
printf '#include "cdmp/io/dmp_json.hpp"\n#include <pybind11/numpy.h>\n#include <fmt/format.h>\n' >bad/python/src/ok.cpp
printf '#include "cdmp/dmp.hpp"\n#include <vector>\n#include <Eigen/Core>\n#include <nanoflann.hpp>\n#include <unsupported/Eigen/FFT>\n' >bad/src/core/ok.cpp
status=0
python3 "$checker" bad >bad.out || status=$?
[ "$status" = 1 ] || fail "the checker passed a tree with wrong includes (status $status)"
for file in src/core/x.cpp src/core/y.cpp include/cdmp/z.hpp include/cdmp/t.hpp include/cdmp/f.hpp src/io/w.cpp include/cdmp/io/v.hpp \
            src/io/u.cpp tools/a/a.cpp python/src/s.cpp python/src/r.cpp; do
  grep -q "^$file:1: " bad.out || { cat bad.out >&2; fail "the checker missed the include of $file"; }
done
if grep -q "ok.cpp" bad.out; then cat bad.out >&2; fail "the checker refused an allowed include"; fi
echo "layers: all checks passed"
