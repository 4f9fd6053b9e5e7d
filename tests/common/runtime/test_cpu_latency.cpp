// The CPU wake-up latency request of a real-time run (issue 25, docs/realtime-stalls.md §8): held
// while the object lives, read back from the kernel's PM QoS device, never asked for below 0.
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <utility>

#include "busride/runtime/realtime.hpp"

namespace busride::runtime {
namespace {

// The kernel's current aggregate request in µs (the lowest one held on the machine), or -1.
std::int64_t current_request_us() {
  const int fd = ::open(cpu_latency_device, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  std::int32_t v = -1;
  const auto n = ::read(fd, &v, sizeof v);
  ::close(fd);
  return n == static_cast<ssize_t>(sizeof v) ? v : -1;
}

TEST(CpuLatency, BelowZeroAsksNothing) {
  const cpu_latency_request none(-1);
  EXPECT_FALSE(none.held());
  EXPECT_TRUE(none.refusal().empty()) << none.refusal();
  const cpu_latency_request empty;
  EXPECT_FALSE(empty.held());
}

TEST(CpuLatency, AHeldRequestIsTheKernelsWhileItLivesAndMovesWithItsObject) {
  cpu_latency_request r(0);
  if (!r.held()) {
    // Without root (or without the device) the refusal names the device and the reason.
    EXPECT_NE(r.refusal().find(cpu_latency_device), std::string::npos) << r.refusal();
    GTEST_SKIP() << "no CPU latency request here: " << r.refusal();
  }
  EXPECT_TRUE(r.refusal().empty());
  // The aggregate is the lowest request on the machine: ours, 0, while it is held.
  EXPECT_EQ(current_request_us(), 0);
  cpu_latency_request moved(std::move(r));
  EXPECT_TRUE(moved.held());
  EXPECT_FALSE(r.held());  // NOLINT(bugprone-use-after-move): the moved-from side holds nothing
  EXPECT_EQ(current_request_us(), 0);
}

}  // namespace
}  // namespace busride::runtime
