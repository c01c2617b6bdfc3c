#include "core/memory.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <algorithm>
#include <limits>

namespace fieldslam::core {

void AdviseHugePages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (data == nullptr || bytes < 2 * kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) {
    // Advisory only: a kernel without THP (or with it disabled) simply ignores the request.
    (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
#else
  (void)data;
  (void)bytes;
#endif
}

bool KeepFreedMemoryForReuse(std::size_t keep_bytes) {
#if defined(__GLIBC__)
  const auto limit = static_cast<std::size_t>(std::numeric_limits<int>::max());
  const int bytes = static_cast<int>(keep_bytes < limit ? keep_bytes : limit);
  // glibc caps the mmap threshold at 32 MiB on 64-bit; an explicit value also switches off its
  // dynamic threshold. Blocks above it (rare) are still mapped per allocation.
  const int mmap_bytes = std::min(bytes, 32 << 20);
  return ::mallopt(M_MMAP_THRESHOLD, mmap_bytes) == 1 && ::mallopt(M_TRIM_THRESHOLD, bytes) == 1;
#else
  (void)keep_bytes;
  return false;
#endif
}

}  // namespace fieldslam::core
