// Counts heap allocations in a test binary: every global operator new, and every ODE
// allocation (through ODE's dSetAllocHandler / dSetReallocHandler). Link
// ubsrl_test_alloc_counter into the binary; it replaces the global operator new.
#ifndef UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_
#define UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_

#include <cstdint>

namespace ubsrl::testing {

// Allocations so far (C++ new + ODE), process-wide.
uint64_t AllocationCount();
// Installs the ODE handlers; call once before creating ODE objects.
void CountOdeAllocations();

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_ALLOC_COUNTER_H_
