// Allocator tuning for the tools (common/cli.hpp: tune_allocator).
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "common/sanitizers.hpp"
#include "common/cli.hpp"

#if defined(__GLIBC__) && defined(__linux__) && !defined(CDMP_SANITIZED)
#define CDMP_TUNE_GLIBC_MALLOC 1
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace cdmp::cli {

namespace {

#ifdef CDMP_TUNE_GLIBC_MALLOC
// Requests up to this size come from the heap, not from a mapping of their own (glibc's limit).
constexpr int kMmapThreshold = 32 << 20;
// Extra bytes the heap grows by whenever it grows: the first growth, made here, gives the region
// that is marked for transparent huge pages.
constexpr int kTopPad = 1 << 30;
constexpr int kDefaultTopPad = 128 << 10;  // glibc's, mallopt(3)
// Free memory at the top of the heap is kept up to this size instead of given back at once.
constexpr int kTrimThreshold = 256 << 20;
constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
#endif

}  // namespace

bool tune_allocator() {
#ifdef CDMP_TUNE_GLIBC_MALLOC
  if (const char* setting = std::getenv("CDMP_HUGEPAGES");
      setting != nullptr && std::strcmp(setting, "0") == 0) {
    return false;
  }
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) != 1 || mallopt(M_TOP_PAD, kTopPad) != 1 ||
      mallopt(M_TRIM_THRESHOLD, kTrimThreshold) != 1) {
    return false;
  }
  // The heap's free top chunk ends at the break; new requests are carved from its start.
  const auto brk = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t top = brk - mallinfo2().keepcost;
  const std::uintptr_t first = (top + kHugePage - 1) & ~(kHugePage - 1);
  // A filler block up to `first`, kept for the life of the process (it is virtual memory: only
  // its header is ever touched), so the tools' arrays start on a huge-page boundary. A chunk is
  // the request plus a 16-byte header.
  if (first - top > 32) {
    [[maybe_unused]] void* volatile filler = std::malloc(first - top - 16);
  }
  // Grow the heap by kTopPad now (no page of it is touched) and mark it for huge pages.
  void* volatile probe = std::malloc(1 << 20);  // volatile: the compiler may not drop the pair
  std::free(probe);
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  if (end <= first + kHugePage) {
    // The heap could not grow so far (strict overcommit, a memory limit): glibc's default pad
    // again, so that later growths do not each ask for kTopPad and fall back to mappings.
    mallopt(M_TOP_PAD, kDefaultTopPad);
    return false;
  }
  // Fails harmlessly (EINVAL) where the kernel has no transparent huge pages.
  return madvise(reinterpret_cast<void*>(first), end - first, MADV_HUGEPAGE) == 0;
#else
  return false;
#endif
}

}  // namespace cdmp::cli
