/**
 * @file huge_pages.hpp
 * @brief Asks the kernel to back a large, freshly reserved buffer with
 *        transparent huge pages (madvise(MADV_HUGEPAGE), Linux): reading a
 *        6-h IMU record fills ~450 MB of samples, and at 4-KiB pages the
 *        first touch of each page (a fault) costs as much as decoding its
 *        records. Advice only: where the kernel declines, nothing changes.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <sys/mman.h>
#include <unistd.h>

namespace strapgrav::detail {

/// Buffers smaller than this are left alone (a huge page is 2 MiB).
inline constexpr std::size_t kHugePageAdviceMinBytes = std::size_t{8} << 20;

/// Advises huge pages for the whole pages inside [data, data + bytes).
inline void advise_huge_pages(const void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  if (bytes < kHugePageAdviceMinBytes) return;
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + page - 1) / page * page;
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) / page * page;
  if (end > begin) (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace strapgrav::detail
