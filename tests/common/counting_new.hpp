// tests/common/counting_new.hpp — replaces the global operator new/delete of the test executable
// that includes it with versions that count every allocation, so a test can show that a hot path
// performs none. Include it from exactly one translation unit per executable (each library test is
// one TU), never from library code.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace unirelo_test {

/// Allocations made through operator new since the program started (all threads).
inline std::atomic<long> g_allocation_count{0};

[[nodiscard]] inline long allocation_count() { return g_allocation_count.load(std::memory_order_relaxed); }

/// RAII window: count() is the number of allocations since construction.
class CountingWindow {
 public:
  CountingWindow() : start_(allocation_count()) {}
  [[nodiscard]] long count() const { return allocation_count() - start_; }

 private:
  long start_;
};

namespace detail {
inline void* counted_alloc(std::size_t n) {
  g_allocation_count.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
inline void* counted_aligned_alloc(std::size_t n, std::size_t align) {
  g_allocation_count.fetch_add(1, std::memory_order_relaxed);
  const std::size_t rounded = ((n == 0 ? 1 : n) + align - 1) / align * align;
  return std::aligned_alloc(align, rounded);
}
inline void* or_throw(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace detail
}  // namespace unirelo_test

// Replacement functions must not be declared inline; this header is included by one TU only. They are
// also kept out of line (noinline) so the compiler never pairs an inlined malloc with a new-expression
// (GCC's -Wmismatched-new-delete) or elides a counted allocation.
#define UNIRELO_TEST_REPLACED __attribute__((noinline))
UNIRELO_TEST_REPLACED void* operator new(std::size_t n) { return unirelo_test::detail::or_throw(unirelo_test::detail::counted_alloc(n)); }
UNIRELO_TEST_REPLACED void* operator new[](std::size_t n) { return unirelo_test::detail::or_throw(unirelo_test::detail::counted_alloc(n)); }
UNIRELO_TEST_REPLACED void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return unirelo_test::detail::counted_alloc(n); }
UNIRELO_TEST_REPLACED void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return unirelo_test::detail::counted_alloc(n); }
UNIRELO_TEST_REPLACED void* operator new(std::size_t n, std::align_val_t a) {
  return unirelo_test::detail::or_throw(unirelo_test::detail::counted_aligned_alloc(n, static_cast<std::size_t>(a)));
}
UNIRELO_TEST_REPLACED void* operator new[](std::size_t n, std::align_val_t a) {
  return unirelo_test::detail::or_throw(unirelo_test::detail::counted_aligned_alloc(n, static_cast<std::size_t>(a)));
}
UNIRELO_TEST_REPLACED void operator delete(void* p) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete[](void* p) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete(void* p, std::size_t) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
UNIRELO_TEST_REPLACED void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#undef UNIRELO_TEST_REPLACED
