// Test and benchmark support (not part of the library): counts heap allocations by
// interposing malloc/calloc/realloc (Eigen's dynamic temporaries call malloc directly, so an
// operator-new counter would miss them). Defines the functions: include it in exactly one
// translation unit of a test or benchmark binary. Off (SEPSIM_COUNT_MALLOC undefined) under
// AddressSanitizer, which owns malloc, and without glibc.
#pragma once

#include <atomic>
#include <cstddef>

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define SEPSIM_COUNT_MALLOC 1
namespace {
std::atomic<long> g_mallocs{0};
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif
