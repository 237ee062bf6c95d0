#!/usr/bin/env python3
"""The include-direction check of ARCHITECTURE.md: core <- io <- tools/common <- tools.

Usage: layers.py SOURCE_TREE    exit 0 when every #include points the right way, else 1 with one
line per violation ("src/io/csv.cpp:17: io includes common/cli.hpp").

Rooms and what each may include:
  core    include/cdmp/*.hpp, include/cdmp/detail/, src/core/: the C++ standard library, Eigen,
          core headers ("cdmp/<name>.hpp", "cdmp/detail/..."), its own private headers; fmt,
          nanoflann (header-only, the k-d tree of lwr.cpp) and Eigen's unsupported modules
          (unsupported/Eigen/FFT, the C_p spectrum of smoothing.cpp) only in src/core/, never in a
          public header.
  io      include/cdmp/io/, src/io/: core and io headers; HDF5, nlohmann-json and fmt only in
          src/io/ (the public headers carry none of them).
  common  tools/common/: core, io, common headers, CLI11 and the rest.
  tool    tools/<tool>/: everything but another tool's folder.
  binding python/src/ (the Python module): core and io headers, pybind11, fmt and Eigen; never
          tools/common (the binding links cdmp::core and cdmp::io only) nor a format library.
"""
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
STD = re.compile(r"^[a-z_0-9]+(\.h)?$")  # <vector>, <cmath>, <unistd.h>, <sys/...> below
SYSTEM_C = ("sys/", "linux/", "asm/")


def room_of(rel):
    parts = rel.parts
    if parts[:2] == ("include", "cdmp"):
        return "io" if len(parts) > 3 and parts[2] == "io" else "core"
    if parts[:2] == ("src", "core"):
        return "core"
    if parts[:2] == ("src", "io"):
        return "io"
    if parts[:2] == ("tools", "common"):
        return "common"
    if parts[0] == "tools" and len(parts) > 2:
        return "tool:" + parts[1]
    if parts[:2] == ("python", "src"):
        return "binding"
    return None


def project_room(name):
    """The room of a quoted project header, or None for a local (same-folder) name."""
    if name.startswith("cdmp/io/"):
        return "io"
    if name == "cdmp/version.hpp":
        return "common"  # generated for --version: the tools' matter
    if name.startswith("cdmp/"):
        return "core"
    if name.startswith("common/"):
        return "common"
    return None


def violation(room, rel, bracket, name):
    source = rel.parts[0] != "include"  # a source or a private header, never installed
    if bracket == '"':
        if name.startswith("../") or "/../" in name:
            return "a relative path outside its folder"
        target = project_room(name)
        if target is None:
            return None  # a private header next to the file
        order = {"core": 0, "io": 1, "common": 2, "binding": 1}
        mine = order.get(room, 3)
        if order[target] > mine:
            return "a header of a later room (" + target + ")"
        return None
    # <...>
    if room.startswith("tool") or room == "common":
        return None
    if STD.match(name) or name.startswith(SYSTEM_C):
        return None
    if name.startswith("Eigen/"):
        return None
    if name.startswith("fmt/"):
        return None if source else "fmt in a public header"
    if room == "binding" and name.startswith("pybind11/"):
        return None
    if room == "core" and name == "nanoflann.hpp":
        return None if source else "nanoflann in a public header"
    if room == "core" and name.startswith("unsupported/Eigen/"):
        return None if source else "Eigen's unsupported modules in a public header"
    if room == "io" and (name.startswith("H5") or name.startswith("nlohmann/")):
        return None if source else "a format library in a public header"
    return "a library outside its room"


def check(top):
    top = pathlib.Path(top)
    problems = []
    for path in sorted(list(top.glob("include/**/*.hpp")) + list(top.glob("src/**/*.[ch]pp")) +
                       list(top.glob("tools/**/*.[ch]pp")) + list(top.glob("python/src/*.[ch]pp"))):
        rel = path.relative_to(top)
        room = room_of(rel)
        if room is None:
            problems.append(f"{rel}: a source outside every room")
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            bracket, name = match.groups()
            if room.startswith("tool:") and name.startswith("tools/"):
                problems.append(f"{rel}:{number}: a tool includes another tool's file {name}")
                continue
            why = violation(room, rel, bracket, name)
            if why:
                problems.append(f"{rel}:{number}: {room} includes {name}: {why}")
    return problems


def main():
    problems = check(sys.argv[1])
    for problem in problems:
        print(problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
