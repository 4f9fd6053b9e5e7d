// The per-thread heap allocation counter (issue 25): every malloc-family call and every new on
// the calling thread counts, others' do not, arithmetic does not.
#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>

#include "busride/runtime/alloc_counter.hpp"

namespace busride::runtime {
namespace {

// Through volatile pointers, so the compiler can neither elide nor merge the calls.
void* (*volatile do_malloc)(std::size_t) = std::malloc;
void* (*volatile do_calloc)(std::size_t, std::size_t) = std::calloc;
void* (*volatile do_realloc)(void*, std::size_t) = std::realloc;

TEST(AllocCounter, CountsEachAllocationOnTheCallingThread) {
  if (!alloc_counting()) GTEST_SKIP() << "not counted in a sanitizer build";
  const auto before = thread_allocations();
  void* p = do_malloc(100);
  void* q = do_calloc(4, 8);
  void* r = do_realloc(p, 4000);
  EXPECT_EQ(thread_allocations(), before + 3);
  std::free(q);
  std::free(r);
  EXPECT_EQ(thread_allocations(), before + 3);  // free is not an allocation
}

TEST(AllocCounter, AnotherThreadsAllocationsAreItsOwn) {
  if (!alloc_counting()) GTEST_SKIP() << "not counted in a sanitizer build";
  std::uint64_t theirs = 99;
  std::thread t([&] {
    const auto start = thread_allocations();
    for (int i = 0; i < 10; ++i) std::free(do_malloc(64));
    theirs = thread_allocations() - start;
  });
  t.join();
  EXPECT_EQ(theirs, 10u);
  const auto before = thread_allocations();
  std::thread([] { std::free(do_malloc(64)); }).join();  // ours: only what creating it takes
  EXPECT_LT(thread_allocations() - before, 10u);
}

}  // namespace
}  // namespace busride::runtime
