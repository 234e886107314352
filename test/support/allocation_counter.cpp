// The replacement global operator new/delete (malloc-based, counting). In a
// translation unit of its own so no caller sees new and free side by side.
#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
}

namespace amc::test {
long allocations() { return g_allocations.load(std::memory_order_relaxed); }
#if defined(__SANITIZE_ADDRESS__)
bool allocation_counting_available() { return false; }
#else
bool allocation_counting_available() { return true; }
#endif
}  // namespace amc::test

#if !defined(__SANITIZE_ADDRESS__)
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
