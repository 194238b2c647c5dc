#include "tests/support/alloc_counter.h"

#include <ode/ode.h>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<uint64_t> g_allocations{0};

void* OdeAlloc(dsizeint size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size);
}
void* OdeRealloc(void* p, dsizeint /*old_size*/, dsizeint new_size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::realloc(p, new_size);
}
void OdeFree(void* p, dsizeint /*size*/) { std::free(p); }

}  // namespace

namespace ubsrl::testing {

uint64_t AllocationCount() { return g_allocations.load(std::memory_order_relaxed); }

void CountOdeAllocations() {
  dSetAllocHandler(&OdeAlloc);
  dSetReallocHandler(&OdeRealloc);
  dSetFreeHandler(&OdeFree);
}

}  // namespace ubsrl::testing

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
