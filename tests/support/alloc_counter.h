// Counts heap allocations in a test binary: every replaceable form of global operator new,
// and (outside sanitizer builds, which bring their own allocator) glibc's malloc family,
// forwarded to __libc_*, so Eigen's and ODE's allocations count too. Link
// ubsrl_test_alloc_counter into the binary.
#ifndef UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_
#define UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_

#include <cstdint>

namespace ubsrl::testing {

uint64_t NewCount();
uint64_t MallocCount();  // 0 forever in sanitizer builds
// NewCount() + MallocCount().
uint64_t AllocationCount();
// Whether malloc is counted in this build.
bool CountsMalloc();

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_
