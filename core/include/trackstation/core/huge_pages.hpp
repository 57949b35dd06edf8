#pragma once
// reserve_huge: a vector's capacity for a long run's or log's data (an hour at 100 Hz: 86 MB of
// telemetry, 78 MB of run samples; a 90,000-step simulation: 20 MB), backed by transparent huge pages where
// the kernel offers them (Linux, THP "madvise" or "always"): 2 MiB pages instead of about 20,000 first-touch
// faults of 4 KiB each, which cost a report more CPU than decoding that data, and a long simulation more than
// its steps. Elsewhere, and for small vectors, a plain reserve. Thread: any.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ts::core {

/// Whether advised memory gets huge pages: transparent huge pages "always" or "madvise" (read once).
inline bool huge_pages_available() {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  static const bool available = [] {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(in, line);
    return line.find("[always]") != std::string::npos || line.find("[madvise]") != std::string::npos;
  }();
  return available;
#else
  return false;
#endif
}

/// Advises [p, p + bytes): the whole 2 MiB pages inside it (none for a short range). Advice only:
/// the contents and the allocation are unchanged.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto first = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t begin = (first + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (first + bytes) & ~(kHuge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

/// v.reserve(n), the new capacity advised (before it is touched) when it is at least 4 MiB.
template <typename T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (n <= v.capacity()) return;
  v.reserve(n);
  if (n * sizeof(T) >= (std::size_t{4} << 20)) advise_huge_pages(v.data(), n * sizeof(T));
}

}  // namespace ts::core
