#include "busride/runtime/alloc_counter.hpp"

#include <execinfo.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

#include "busride/common/vendor_code.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define BUSRIDE_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define BUSRIDE_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef BUSRIDE_COUNT_ALLOCATIONS
#define BUSRIDE_COUNT_ALLOCATIONS 1
#endif

namespace {
// initial-exec: a plain TLS slot, usable inside malloc itself (no lazy TLS allocation).
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t allocations = 0;
// ... of which inside a DDS vendor's code (common::vendor_code).
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t vendor_allocations = 0;
__attribute__((tls_model("initial-exec"))) thread_local bool trap = false;
std::atomic<int> traps_left{0};  // stacks still to print in this process

inline void count() {
  ++allocations;
  const bool vendor = busride::common::in_vendor_code();
  vendor_allocations += vendor;
  if (__builtin_expect(trap, false)) {
    trap = false;  // backtrace() may allocate on its first use: no recursion
    if (traps_left.fetch_sub(1) <= 0) return;
    // Stack by stack in one write each, named by the process (several write to one log).
    char text[8192];
    int used = std::snprintf(text, sizeof text,
                             "busride[%d]: heap allocation on the step path after warm-up%s at:\n",
                             static_cast<int>(::getpid()), vendor ? " (in the DDS vendor)" : "");
    void* frames[48];
    const int n = ::backtrace(frames, 48);
    if (char** names = ::backtrace_symbols(frames, n)) {
      for (int i = 0; i < n && used < static_cast<int>(sizeof text); ++i)
        used += std::snprintf(text + used, sizeof text - static_cast<std::size_t>(used), "%s\n",
                              names[i]);
      std::free(names);
    }
    (void)!::write(2, text, static_cast<std::size_t>(std::min<int>(used, sizeof text)));
    trap = true;  // every allocation of the step, until the stacks set are printed
  }
}
}  // namespace

#if BUSRIDE_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);

void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  if (align % sizeof(void*) != 0 || (align & (align - 1)) != 0) return 22;  // EINVAL
  count();
  void* p = __libc_memalign(align, n);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  count();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  count();
  return __libc_pvalloc(n);
}
}
#endif

namespace busride::runtime {

bool alloc_counting() {
  return BUSRIDE_COUNT_ALLOCATIONS != 0;
}
std::uint64_t thread_allocations() {
  return allocations;
}
std::uint64_t thread_vendor_allocations() {
  return vendor_allocations;
}
void arm_alloc_trap(bool on) {
  trap = on && traps_left.load() > 0;
}
void set_alloc_traps(int stacks) {
  traps_left.store(stacks);
}

}  // namespace busride::runtime
