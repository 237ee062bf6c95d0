#!/usr/bin/env bash
# Build the `fuzz` preset (clang, libFuzzer, ASan + UBSan) and run each reader's fuzz target for a
# bounded time: the suite's long mode, not the default CI run.
# Usage: scripts/fuzz.sh [SECONDS per target, default 60] [READER...]
#   (readers: csv json hdf5 npy robomimic mcap)
# Crashes are written to build/fuzz/crashes/; each one found becomes a regression test.
# The fuzzer keeps going after a crash, a timeout or a memory blow-up (libFuzzer's fork mode), and
# each input it kept is run again and sorted by where its report points: into libhdf5 (the first
# frame of code, past the sanitizer's and the allocator's, is an H5 function: a known class of
# bugs of Debian's libhdf5, see fuzz/known-libhdf5/README.md) or into cdmp. Exit status 1 when
# cdmp is at fault or a fuzzer could not run, else 0; the libhdf5 ones are listed either way.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
seconds=${1:-60}
shift $(($# > 0 ? 1 : 0))
readers=("$@")
[ ${#readers[@]} -gt 0 ] || readers=(csv json hdf5 npy robomimic mcap)
cd "$top"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j 2 --target fuzz-csv fuzz-json fuzz-hdf5 fuzz-npy fuzz-robomimic fuzz-mcap \
  make-synthetic cdmp-fit
out="$top/build/fuzz"
mkdir -p "$out/crashes"
status=0
export LSAN_OPTIONS=suppressions="$top/fuzz/lsan.supp"
# HDF5 itself asks malloc for (size_t)-1 on some corrupted files and copes with the NULL: let
# ASan return NULL too instead of reporting it (found by fuzz-hdf5, inside libhdf5).
export ASAN_OPTIONS=allocator_may_return_null=1
limits=(-max_len=65536 -rss_limit_mb=2048 -malloc_limit_mb=16384 -timeout=20)

# where REPORT: "libhdf5" when the first frame of code in a sanitizer or libFuzzer report is a
# function of libhdf5 (H5..., also its C++ API H5::...), else "cdmp". Frames of the sanitizer
# runtime, its interceptors and the allocator are skipped; a report without frames is cdmp's.
where() {
  awk '
    / #[0-9]+ 0x[0-9a-f]+ in / {
      sub(/.* in /, ""); name = $1
      if (name ~ /^(__asan|__interceptor_|__sanitizer|__ubsan|__lsan|__libc_|__GI_|fuzzer::)/) next
      if (name ~ /^\(/) next  # no symbol: a frame of libc or of the signal return
      if (name ~ /^(malloc|calloc|realloc|free|memcpy|memmove|memset|strlen|strnlen|operator)$/) next
      print (name ~ /^H5/ ? "libhdf5" : "cdmp"); found = 1; exit
    }
    END { if (!found) print "cdmp" }' "$1"
}

# seeds READER CORPUS: small files of the foreign layouts, written by numpy and h5py (Debian's
# python3-numpy and python3-h5py), which the repository does not hold.
seeds() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys, numpy as np
reader, corpus = sys.argv[1:3]
poses = np.tile([0.0, 0, 0, 0, 0, 0, 1], (5, 1))
if reader == "mcap":  # a ROS 2 recording: one PoseStamped topic in a chunk, one message outside
    import struct, zlib
    s = lambda t: struct.pack("<I", len(t)) + t
    rec = lambda op, c: bytes([op]) + struct.pack("<Q", len(c)) + c
    cdr = lambda j: b"\0\1\0\0" + struct.pack("<iI", 1700000000, j * 10**7) + s(b"b\0") + \
        b"\0" * 2 + struct.pack("<7d", 0.1 * j, 0, 0, 0, 0, 0, 1)
    inner = rec(3, struct.pack("<H", 1) + s(b"geometry_msgs/msg/PoseStamped") + s(b"ros2msg") + s(b"")) + \
        rec(4, struct.pack("<HH", 1, 1) + s(b"/p") + s(b"cdr") + struct.pack("<I", 0)) + \
        b"".join(rec(5, struct.pack("<HIQQ", 1, j, j, j) + cdr(j)) for j in range(5))
    chunk = rec(6, struct.pack("<QQQI", 0, 4, len(inner), zlib.crc32(inner)) + s(b"") +
                struct.pack("<Q", len(inner)) + inner)
    end = rec(15, struct.pack("<I", 0)) + rec(2, struct.pack("<QQI", 0, 0, 0)) + b"\x89MCAP0\r\n"
    open(corpus + "/seed.mcap", "wb").write(b"\x89MCAP0\r\n" + rec(1, s(b"ros2") + s(b"")) +
                                            chunk + rec(5, struct.pack("<HIQQ", 1, 5, 5, 5) + cdr(5)) + end)
elif reader == "npy":
    np.save(corpus + "/seed.npy", poses)
    np.save(corpus + "/seed2.npy", np.asfortranarray(np.stack([poses, poses]).astype(">f4")))
else:
    import h5py
    with h5py.File(corpus + "/seed.hdf5", "w") as f:
        for n in (0, 1):
            f[f"data/demo_{n}/obs/robot0_eef_pos"] = poses[:, :3]
            f[f"data/demo_{n}/obs/robot0_eef_quat"] = poses[:, 3:]
PY
}

for reader in "${readers[@]}"; do
  corpus="$out/corpus-$reader"
  mkdir -p "$corpus"
  # Seeds: the repository's own example files of that kind.
  case $reader in
    csv) find data tests -name '*.csv' -size -64k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    json) find data tests -name '*.json' -size -64k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    hdf5) find data tests -name '*.h5' -size -256k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    npy) find data tests -name '*.npy' -size -64k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    robomimic) find data tests -name '*.hdf5' -size -256k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
  esac
  # The repository has few small files of each kind: add the tools' own, so the fuzzer starts
  # past the signature and the header (without a seed, fuzz-hdf5 never left the superblock).
  case $reader in
    csv) "$out/make-synthetic" slerp --count 2 --rate 10 -o "$corpus/seed.csv" ;;
    json) "$out/make-synthetic" slerp --truth 30 --rate 20 -o "$out/seed.csv" &&
      "$out/cdmp-fit" "$out/seed.csv" -N 5 -o "$corpus/seed.json" ;;
    hdf5)
      "$out/make-synthetic" slerp --count 2 --rate 10 -o "$corpus/seed.h5"
      "$out/make-synthetic" slerp --count 2 --rate 10 --no-derivatives --count2 2 -o "$corpus/seed2.h5"
      ;;
    npy | robomimic | mcap) seeds "$reader" "$corpus" ;;
  esac
  echo "== fuzz-$reader: $seconds s" >&2
  started="$out/.fuzz-$reader.started"
  : >"$started"
  ran=0
  "$out/fuzz/fuzz-$reader" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" "${limits[@]}" -artifact_prefix="$out/crashes/$reader-" \
    "$corpus" 2>"$out/fuzz-$reader.log" || ran=$?
  grep -E '^#[0-9]+: cov: .* exec/s' "$out/fuzz-$reader.log" | tail -n 1 | sed "s/^/fuzz-$reader: /" >&2
  found=$(find "$out/crashes" -name "$reader-*" -newer "$started" -not -name '*.report' | sort)
  if [ "$ran" -ne 0 ] && [ -z "$found" ]; then
    echo "fuzz.sh: error: fuzz-$reader exited $ran without an input to show for it:" >&2
    tail -n 20 "$out/fuzz-$reader.log" >&2
    status=1
    continue
  fi
  for input in $found; do
    "$out/fuzz/fuzz-$reader" "${limits[@]}" "$input" >"$input.report" 2>&1 || true
    kind=$(grep -m1 -oE 'ERROR: [A-Za-z]+: [a-z-]+|runtime error|detected memory leaks|timeout' \
      "$input.report" || true)
    if [ -z "$kind" ]; then
      # Kept by the fuzzer but harmless alone (it failed after what earlier inputs left, or
      # near a memory limit): listed, not counted.
      echo "fuzz-$reader: not reproduced alone: $input (report: $input.report)" >&2
      continue
    fi
    at=$(where "$input.report")
    echo "fuzz-$reader: $at: $kind: $input (report: $input.report)" >&2
    [ "$at" = libhdf5 ] || status=1
  done
done
exit $status
