// The cache-line size used to keep hot atomics apart (no false sharing between a word one
// thread writes and a word other threads read).
#ifndef UBSRL_COMMON_CONCURRENCY_CACHE_LINE_H_
#define UBSRL_COMMON_CONCURRENCY_CACHE_LINE_H_

#include <cstddef>

namespace ubsrl::concurrency::internal {

// 64 bytes on x86-64. Not std::hardware_destructive_interference_size: GCC 12 warns
// (-Winterference-size) when a header uses it, since it changes with -mtune.
inline constexpr std::size_t kCacheLineSize = 64;

}  // namespace ubsrl::concurrency::internal

#endif  // UBSRL_COMMON_CONCURRENCY_CACHE_LINE_H_
