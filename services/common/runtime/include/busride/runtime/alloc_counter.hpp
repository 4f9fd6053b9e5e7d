#pragma once
// Heap allocations per thread (issue 25: no heap allocation on the step path after warm-up).
// busride's executables replace malloc, calloc, realloc and the aligned allocators with thin
// wrappers that count on the calling thread and forward to glibc's own (__libc_malloc, ...), so
// every allocation counts: C++ new, Eigen, protobuf and both DDS vendors' C code alike. Not in
// sanitizer builds (the sanitizers own malloc there): counting() is then false.
//
// BUSRIDE_ALLOC_TRAP=N in a component's environment prints the stacks of the first N allocations
// the runtime sees on steps after warm-up (runtime::component_runtime), to name where they are.
#include <cstdint>

namespace busride::runtime {

// Whether allocations are counted in this build.
bool alloc_counting();
// Allocations made by the calling thread so far.
std::uint64_t thread_allocations();
// Those of them made inside a DDS vendor's code (common::vendor_code: the transport marks its
// calls into the vendor libraries).
std::uint64_t thread_vendor_allocations();
// While armed, the calling thread's next allocation prints its stack to stderr, as long as
// some of the `stacks` set for the process are left.
void arm_alloc_trap(bool on);
void set_alloc_traps(int stacks);

}  // namespace busride::runtime
