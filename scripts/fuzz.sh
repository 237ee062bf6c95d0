#!/usr/bin/env bash
# Build the `fuzz` preset (clang, libFuzzer, ASan + UBSan) and run each reader's fuzz target for a
# bounded time: the suite's long mode, not the default CI run.
# Usage: scripts/fuzz.sh [SECONDS per target, default 60] [READER...]   (readers: csv json hdf5)
# Crashes are written to build/fuzz/crashes/; each one found becomes a regression test.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
seconds=${1:-60}
shift $(($# > 0 ? 1 : 0))
readers=("$@")
[ ${#readers[@]} -gt 0 ] || readers=(csv json hdf5)
cd "$top"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j 2 --target fuzz-csv fuzz-json fuzz-hdf5 make-synthetic cdmp-fit
out="$top/build/fuzz"
mkdir -p "$out/crashes"
status=0
for reader in "${readers[@]}"; do
  corpus="$out/corpus-$reader"
  mkdir -p "$corpus"
  # Seeds: the repository's own example files of that kind.
  case $reader in
    csv) find data tests -name '*.csv' -size -64k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    json) find data tests -name '*.json' -size -64k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
    hdf5) find data tests -name '*.h5' -size -256k -exec cp {} "$corpus/" \; 2>/dev/null || true ;;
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
  esac
  echo "== fuzz-$reader: $seconds s" >&2
  # HDF5 itself asks malloc for (size_t)-1 on some corrupted files and copes with the NULL: let
  # ASan return NULL too instead of reporting it (found by fuzz-hdf5, inside libhdf5).
  LSAN_OPTIONS=suppressions="$top/fuzz/lsan.supp" ASAN_OPTIONS=allocator_may_return_null=1 \
    "$out/fuzz/fuzz-$reader" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -malloc_limit_mb=16384 -timeout=20 \
    -artifact_prefix="$out/crashes/$reader-" -print_final_stats=1 "$corpus" 2>"$out/fuzz-$reader.log" ||
    status=1
  grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$out/fuzz-$reader.log" | sed "s/^/fuzz-$reader: /" >&2
done
exit $status
