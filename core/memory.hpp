#pragma once
/// Large buffers backed by transparent huge pages. On this project's machines first-touch page
/// faults (4 KiB at a time) cost more than the arithmetic of a million-pose evaluation; asking
/// the kernel for 2 MiB pages on freshly reserved memory removes most of them.

#include <cstddef>
#include <vector>

namespace fieldslam::core {

/// Asks Linux to back the whole 2 MiB pages inside [data, data + bytes) with transparent huge
/// pages (madvise MADV_HUGEPAGE). A no-op for ranges under 4 MiB and on other systems; call it
/// on memory that has not been touched yet.
void AdviseHugePages(const void* data, std::size_t bytes);

/// Keeps freed heap memory in the process instead of returning it to the kernel (glibc:
/// M_MMAP_THRESHOLD and M_TRIM_THRESHOLD raised to `keep_bytes`). A scan stream allocates and
/// frees megabyte-sized buffers every 100 ms; by default glibc maps each one fresh, and the
/// page faults of touching it again cost more than registering the scan. Process-wide, so it
/// is the program's choice: the command-line tool calls it at start-up, an embedding program
/// may. Returns false where the allocator has no such setting.
bool KeepFreedMemoryForReuse(std::size_t keep_bytes = std::size_t{256} << 20);

/// v.reserve(n), then AdviseHugePages on the new storage (for buffers of millions of items).
template <class T, class A>
void ReserveLarge(std::vector<T, A>& v, std::size_t n) {
  v.reserve(n);
  AdviseHugePages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace fieldslam::core
